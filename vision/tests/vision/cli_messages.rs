//! What `tarantula track` prints on damaged input: its own one line, nothing from OpenCV or
//! the decoders under it (libpng, FFmpeg); and `track map` keeps the markers whose edges it
//! cannot fit, with their cornerSubPix corners.

use crate::support::{data, s, track};
use std::path::Path;

/// A 10-frame MJPG video of a rendered six-marker wall in `dir`, and the wall's map.
fn video(dir: &Path) -> (String, String) {
    let map = dir.join("wall.json");
    track(&["markers", "--ids", "0-5", "--cols", "3", "--gap-mm", "400"])
        .args(["-o", s(&dir.join("wall.svg")), "--map", s(&map)])
        .assert()
        .success();
    let path = dir.join("path.csv");
    let rows: String = std::fs::read_to_string(data!("synthetic/path.csv"))
        .unwrap()
        .lines()
        .take(11)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&path, rows).unwrap();
    let avi = dir.join("walk.avi");
    track(&["render", "-c", data!("paper_camera.yml"), "-m", s(&map)])
        .args(["-p", s(&path), "-o", s(&avi), "--fourcc", "MJPG", "-q"])
        .assert()
        .success();
    (s(&avi).to_string(), s(&map).to_string())
}

/// The lines of a command's stderr.
fn stderr_lines(out: &std::process::Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn a_corrupt_png_and_a_cut_video_give_only_the_tools_line() {
    let dir = tempfile::tempdir().unwrap();
    let (avi, map) = video(dir.path());
    // the first 3000 bytes of a PNG frame: libpng itself reports "Read Error"
    let frames = dir.path().join("frames");
    std::fs::create_dir(&frames).unwrap();
    let png = std::fs::read(data!("real/gboriginal.png")).unwrap();
    let bad = frames.join("bad.png");
    std::fs::write(&bad, &png[..3000]).unwrap();
    let camera = data!("paper_camera.yml");
    for args in [
        vec![
            "poses",
            s(&bad),
            "-c",
            camera,
            "-m",
            &map,
            "--fps",
            "40",
            "-q",
        ],
        vec!["detect", s(&bad), "-q"],
        vec!["map", s(&frames), "-c", camera, "-q"],
    ] {
        let out = track(&args).output().unwrap();
        let lines = stderr_lines(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {lines:?}");
        assert_eq!(lines.len(), 1, "{args:?}: {lines:?}");
        assert!(lines[0].starts_with("tarantula: ") && lines[0].contains("bad.png"));
    }
    // the video cut in half: FFmpeg's decoder complains about the last, partial frame
    let bytes = std::fs::read(&avi).unwrap();
    let cut = dir.path().join("cut.avi");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = track(&["poses", s(&cut), "-c", camera, "-m", &map, "-q"])
        .args(["-o", s(&dir.path().join("poses.csv"))])
        .output()
        .unwrap();
    let lines = stderr_lines(&out);
    assert!(out.status.success(), "{lines:?}");
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].starts_with("tarantula: warning: ") && lines[0].contains("announces 10 frames"),
        "{lines:?}"
    );
}

#[test]
fn map_keeps_markers_whose_edges_cannot_be_fitted() {
    // OpenCV's ChArUco photo: 17 markers, small and close to the chessboard's squares; all 17
    // are in the map, edge-fitted or (where an edge fit fails) with cornerSubPix corners
    let dir = tempfile::tempdir().unwrap();
    let out = track(&[
        "map",
        data!("real/choriginal.jpg"),
        "--dictionary",
        "DICT_6X6_250",
    ])
    .args([
        "-c",
        data!("real/tutorial_camera_params.yml"),
        "--marker-size-m",
        "0.02",
    ])
    .args(["-o", s(&dir.path().join("map.json"))])
    .output()
    .unwrap();
    let lines = stderr_lines(&out);
    assert!(out.status.success(), "{lines:?}");
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("map.json")).unwrap()).unwrap();
    let ids: Vec<u64> = doc["markers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_u64().unwrap())
        .collect();
    assert_eq!(ids, (0..17).collect::<Vec<_>>(), "{lines:?}");
}

#[test]
fn every_command_that_reads_a_video_warns_of_a_cut_one_in_the_same_words() {
    let dir = tempfile::tempdir().unwrap();
    let (avi, map) = video(dir.path());
    let bytes = std::fs::read(&avi).unwrap();
    let cut = dir.path().join("cut.avi");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let (cut, camera) = (s(&cut), data!("paper_camera.yml"));
    let out = |name: &str| s(&dir.path().join(name)).to_string();
    let (poses, corners, map_out, cal) = (
        out("poses.csv"),
        out("corners.csv"),
        out("map.json"),
        out("c.yml"),
    );
    let mut warnings = Vec::new();
    for args in [
        vec!["poses", cut, "-c", camera, "-m", &map, "-q", "-o", &poses],
        vec!["detect", cut, "-q", "-o", &corners],
        vec!["map", cut, "-c", camera, "-q", "-o", &map_out],
        // no chessboard in these frames: the warning comes before the refusal
        vec![
            "calibrate",
            cut,
            "--chessboard",
            "9x6",
            "--square-mm",
            "7.8",
            "-q",
            "-o",
            &cal,
        ],
    ] {
        let out = track(&args).output().unwrap();
        let lines = stderr_lines(&out);
        let warning: Vec<&String> = lines.iter().filter(|l| l.contains("warning")).collect();
        assert_eq!(warning.len(), 1, "{args:?}: {lines:?}");
        warnings.push(warning[0].clone());
    }
    assert!(
        warnings[0].starts_with("tarantula: warning: ")
            && warnings[0].contains("announces 10 frames but"),
        "{warnings:?}"
    );
    assert!(warnings.iter().all(|w| *w == warnings[0]), "{warnings:?}");
}

/// A PNG that declares `width x height` grey pixels but holds only a scrap of image data:
/// a decompression bomb's header (its data would be read only after the header).
fn png_declaring(width: u32, height: u32) -> Vec<u8> {
    fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
        out.extend((data.len() as u32).to_be_bytes());
        let start = out.len();
        out.extend(kind);
        out.extend(data);
        // CRC-32 (ISO-HDLC) of the kind and data
        let mut crc = !0u32;
        for &b in &out[start..] {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xedb8_8320
                } else {
                    crc >> 1
                };
            }
        }
        out.extend((!crc).to_be_bytes());
    }
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend(width.to_be_bytes());
    ihdr.extend(height.to_be_bytes());
    ihdr.extend([8, 0, 0, 0, 0]); // 8-bit grey, deflate, adaptive filter, no interlace
    chunk(&mut png, b"IHDR", &ihdr);
    chunk(&mut png, b"IDAT", &[0x78, 0x9c, 0x63, 0x00, 0x00]);
    chunk(&mut png, b"IEND", &[]);
    png
}

#[test]
fn images_over_the_pixel_limit_are_refused_from_their_header_naming_their_size() {
    let dir = tempfile::tempdir().unwrap();
    let bomb = dir.path().join("bomb.png");
    std::fs::write(&bomb, png_declaring(40_000, 40_000)).unwrap();
    // 16384 x 8192 is the limit itself: taken, and then found damaged
    let edge = dir.path().join("edge.png");
    std::fs::write(&edge, png_declaring(16_384, 8_192)).unwrap();
    let out = track(&["detect", s(&bomb), "-q"]).output().unwrap();
    let lines = stderr_lines(&out);
    assert_eq!(out.status.code(), Some(1), "{lines:?}");
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].contains("bomb.png") && lines[0].contains("40000 x 40000 px"),
        "{lines:?}"
    );
    let out = track(&["detect", s(&edge), "-q"]).output().unwrap();
    let lines = stderr_lines(&out);
    assert_eq!(out.status.code(), Some(1), "{lines:?}");
    assert!(!lines[0].contains(" px ("), "{lines:?}");
    // a video whose frames are over the limit (within FFmpeg's): a YUV4MPEG2 stream's header
    let y4m = dir.path().join("big.y4m");
    std::fs::write(
        &y4m,
        b"YUV4MPEG2 W20000 H10000 F25:1 Ip A1:1 Cmono\nFRAME\n\0\0\0\0",
    )
    .unwrap();
    let out = track(&["detect", s(&y4m), "-q"]).output().unwrap();
    let lines = stderr_lines(&out);
    assert_eq!(out.status.code(), Some(1), "{lines:?}");
    assert!(
        lines.len() == 1 && lines[0].contains("big.y4m") && lines[0].contains("20000 x 10000 px"),
        "{lines:?}"
    );
}

#[test]
fn gzip_compressed_images_and_videos_are_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    // the magic bytes of a gzip stream, under an image's name and under a video's
    for name in ["frame.png", "walk.avi.gz"] {
        let path = dir.path().join(name);
        std::fs::write(&path, b"\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03rest").unwrap();
        let out = track(&["detect", s(&path), "-q"]).output().unwrap();
        let lines = stderr_lines(&out);
        assert_eq!(out.status.code(), Some(1), "{name}: {lines:?}");
        assert!(
            lines.len() == 1
                && lines[0].contains(name)
                && lines[0].contains("gzip-compressed: decompress it first"),
            "{name}: {lines:?}"
        );
    }
}

#[test]
fn calibrate_gives_up_a_view_with_no_chessboard_at_once() {
    // a 1280 x 1024 frame of 18 markers and no chessboard, on which OpenCV's fast check at
    // full size passes and the searches after it took minutes; the fast check at half size
    // says at once that there is no board (the bound is a hang's, a hundred times what it
    // takes)
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("wall.json");
    track(&["markers", "--ids", "0-17", "--cols", "6", "--gap-mm", "150"])
        .args(["-o", s(&dir.path().join("wall.svg")), "--map", s(&map)])
        .assert()
        .success();
    let frames = dir.path().join("frames");
    let path = dir.path().join("one.csv");
    let rows: String = std::fs::read_to_string(data!("synthetic/path.csv"))
        .unwrap()
        .lines()
        .take(2)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&path, rows).unwrap();
    track(&["render", "-c", data!("paper_camera.yml"), "-m", s(&map)])
        .args(["-p", s(&path), "-o", s(&frames), "-q"])
        .assert()
        .success();
    let out = track(&["calibrate", s(&frames.join("frame_000000.png"))])
        .args(["--chessboard", "9x6", "--square-mm", "7.8"])
        .args(["-o", s(&dir.path().join("c.yml"))])
        .timeout(std::time::Duration::from_secs(100))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("no 9x6 chessboard found"), "{text}");
}

#[test]
fn render_refuses_more_frames_than_max_rows_unless_raised() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("wall.json");
    track(&[
        "markers",
        "--ids",
        "0-1",
        "-o",
        s(&dir.path().join("w.svg")),
    ])
    .args(["--map", s(&map)])
    .assert()
    .success();
    // 100,001 poses: over the default limit, refused before any frame is rendered
    let many = dir.path().join("many.csv");
    let mut rows = String::from("x_m,y_m,z_m,qw,qx,qy,qz\n");
    for _ in 0..100_001 {
        rows.push_str("0,0,-4,0,1,0,0\n");
    }
    std::fs::write(&many, rows).unwrap();
    let frames = dir.path().join("frames");
    let out = track(&["render", "-c", data!("paper_camera.yml"), "-m", s(&map)])
        .args(["-p", s(&many), "-o", s(&frames), "-q"])
        .output()
        .unwrap();
    let lines = stderr_lines(&out);
    assert_eq!(out.status.code(), Some(1), "{lines:?}");
    assert!(
        lines.len() == 1
            && lines[0].contains("100001 poses")
            && lines[0].contains("--max-rows (100000)"),
        "{lines:?}"
    );
    assert!(!frames.exists());
    // three poses: refused under --max-rows 2, rendered under 3
    let three = dir.path().join("three.csv");
    std::fs::write(
        &three,
        "x_m,y_m,z_m,qw,qx,qy,qz\n0,0,-4,0,1,0,0\n0,0,-4,0,1,0,0\n0,0,-4,0,1,0,0\n",
    )
    .unwrap();
    for (max, ok) in [("2", false), ("3", true)] {
        let out = track(&["render", "-c", data!("paper_camera.yml"), "-m", s(&map)])
            .args(["-p", s(&three), "-o", s(&frames), "-q", "--max-rows", max])
            .output()
            .unwrap();
        assert_eq!(out.status.success(), ok, "{max}: {:?}", stderr_lines(&out));
    }
    assert!(frames.join("frame_000002.png").exists());
}

#[test]
fn map_writes_numbers_and_keys_as_every_document_does() {
    // numbers as in tables (`0`, never `0.0` or `-0`), keys sorted (pose: qw, qx, qy, qz,
    // x_m, y_m, z_m) as every JSON document of the toolkit writes them
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("map.json");
    track(&["map", data!("real/choriginal.jpg"), "-d", "DICT_6X6_250"])
        .args(["-c", data!("real/tutorial_camera_params.yml"), "-q"])
        .args(["--marker-size-m", "0.02", "-o", s(&json)])
        .assert()
        .success();
    let text = std::fs::read_to_string(&json).unwrap();
    // every number token as the shortest text that reads back to it
    let mut numbers = 0;
    for token in text.split(|c: char| c.is_whitespace() || ",[]{}:".contains(c)) {
        if let Ok(v) = token.parse::<f64>() {
            numbers += 1;
            assert!(
                !token.ends_with(".0") && token != "-0" && !(v == 0.0 && token != "0"),
                "{token}"
            );
        }
    }
    assert!(numbers > 100, "{numbers}");
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let origin = doc["origin_id"].as_u64().unwrap();
    let marker = doc["markers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["id"].as_u64() == Some(origin))
        .unwrap();
    // the origin marker's pose is the identity: its position written `0`
    assert_eq!(marker["pose"]["x_m"], 0, "{marker}");
    assert!(text.contains("\"x_m\": 0,"), "{marker}");
    let keys = |object: &str| -> Vec<usize> {
        [
            "\"qw\"", "\"qx\"", "\"qy\"", "\"qz\"", "\"x_m\"", "\"y_m\"", "\"z_m\"",
        ]
        .iter()
        .map(|k| object.find(k).unwrap())
        .collect()
    };
    let first_pose = &text[text.find("\"pose\"").unwrap()..];
    let first_pose = &first_pose[..first_pose.find('}').unwrap()];
    let at = keys(first_pose);
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{first_pose}");
    let top: Vec<usize> = ["\"dictionary\"", "\"format\"", "\"issues\"", "\"markers\""]
        .iter()
        .map(|k| text.find(k).unwrap())
        .collect();
    assert!(top.windows(2).all(|w| w[0] < w[1]), "{text}");
}
