//! `tarantula log`: bags written by independent writers (Foxglove's mcap-ros2-support for
//! MCAP, rosbags for SQLite; `scripts/log_fixtures.py`), exported and compared with the tables
//! that script computed from the same messages; the field's faults; `fk --mcap` read back.

use crate::support::{MODEL, bin, fails, runs};
use std::path::Path;

const FX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/log");

fn fx(name: &str) -> String {
    format!("{FX}/{name}")
}

fn expected(name: &str) -> String {
    std::fs::read_to_string(fx(&format!("expected/{name}.csv"))).unwrap()
}

fn table(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The same header and rows; `t_s` and text exactly, numbers to 1e-12 of their size.
fn assert_same(actual: &str, expected: &str) {
    let (a, e) = (table(actual), table(expected));
    assert_eq!(a.first(), e.first(), "header");
    assert_eq!(a.len(), e.len(), "rows:\n{actual}");
    for (k, (ra, re)) in a.iter().zip(&e).enumerate().skip(1) {
        assert_eq!(ra.len(), re.len(), "row {k}");
        assert_eq!(ra[0], re[0], "t_s of row {k}");
        for (c, (x, y)) in ra.iter().zip(re).enumerate().skip(1) {
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(x), Ok(y)) => assert!(
                    (x - y).abs() <= 1e-12 * y.abs().max(1.0),
                    "row {k} column {}: {x} vs {y}",
                    e[0][c]
                ),
                _ => assert_eq!(x, y, "row {k} column {c}"),
            }
        }
    }
}

fn export(bag: &str, topic: &str, extra: &[&str]) -> String {
    let mut c = bin();
    c.args(["log", "export", bag, "--topic", topic]).args(extra);
    runs(c)
}

/// Every storage: MCAP with zstd, lz4 and no compression, a rosbag2 SQLite folder and its
/// `.db3` alone, and a Humble `.db3` that carries no message definitions.
const BAGS: [&str; 6] = [
    "zstd.mcap",
    "lz4.mcap",
    "plain.mcap",
    "db3",
    "db3/db3.db3",
    "humble.db3",
];

#[test]
fn joint_states_from_every_storage() {
    for bag in BAGS {
        let out = export(&fx(bag), "/joint_states", &["-m", MODEL]);
        assert_same(&out, &expected("joints"));
    }
}

#[test]
fn joint_names_of_a_urdf_model_and_of_a_map() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("robot.urdf");
    let mut c = bin();
    c.args(["model", "urdf", MODEL, "-o", urdf.to_str().unwrap()]);
    runs(c);
    let out = export(
        &fx("zstd.mcap"),
        "/joint_states",
        &["-m", urdf.to_str().unwrap()],
    );
    assert_same(&out, &expected("joints"));
    // a vendor's names: an error naming the first, then mapped
    let mut c = bin();
    c.args([
        "log",
        "export",
        &fx("zstd.mcap"),
        "-t",
        "/joint_states_vendor",
        "-m",
        MODEL,
    ]);
    let err = fails(c, 1);
    assert!(err.contains("joint 'J") && err.contains("--map"), "{err}");
    let map = fx("vendor_map.json");
    let out = export(
        &fx("db3"),
        "/joint_states_vendor",
        &["-m", MODEL, "--map", &map],
    );
    assert_same(&out, &expected("joints_vendor"));
}

#[test]
fn dependent_joints_never_named_follow_the_constraints() {
    let out = export(&fx("lz4.mcap"), "/joint_states_indep", &["-m", MODEL]);
    assert_same(&out, &expected("joints_indep"));
}

#[test]
fn pose_types_and_tf() {
    for bag in ["zstd.mcap", "humble.db3"] {
        let bag = fx(bag);
        assert_same(&export(&bag, "/pose", &[]), &expected("pose"));
        assert_same(&export(&bag, "/odom", &[]), &expected("odom"));
        let pair = ["--parent", "odom", "--child", "base_link"];
        assert_same(&export(&bag, "/tf", &pair), &expected("tf_pair"));
        // odom -> base_link on /tf, base_link -> camera on /tf_static
        let chain = ["--parent", "/odom", "--child", "camera", "--chain"];
        assert_same(&export(&bag, "/tf", &chain), &expected("tf_chain"));
        let mut c = bin();
        c.args(["log", "export", &bag, "-t", "/tf"]);
        let err = fails(c, 2);
        assert!(err.contains("odom -> base_link, base_link -> arm"), "{err}");
    }
}

#[test]
fn other_types_flattened_from_the_bags_definitions() {
    for bag in ["zstd.mcap", "db3"] {
        assert_same(&export(&fx(bag), "/imu", &[]), &expected("imu"));
        // a type only the bag defines
        assert_same(&export(&fx(bag), "/custom", &[]), &expected("custom"));
    }
    // a standard type is read without the bag's definition; an unknown one is not
    assert_same(&export(&fx("humble.db3"), "/imu", &[]), &expected("imu"));
    let mut c = bin();
    c.args(["log", "export", &fx("humble.db3"), "-t", "/custom"]);
    let err = fails(c, 1);
    assert!(
        err.contains("no definition of 'tarantula_test/msg/Sample'"),
        "{err}"
    );
}

#[test]
fn log_time_instead_of_the_stamp() {
    let out = export(&fx("zstd.mcap"), "/pose", &["--time", "log"]);
    // the script logged each pose 1000 ns after its stamp
    let e = table(&expected("pose"));
    let a = table(&out);
    for (ra, re) in a.iter().zip(&e).skip(1) {
        let ns = |s: &str| {
            let (s, f) = s.split_once('.').unwrap_or((s, "0"));
            s.parse::<i64>().unwrap() * 1_000_000_000 + format!("{f:0<9}").parse::<i64>().unwrap()
        };
        assert_eq!(ns(&ra[0]), ns(&re[0]) + 1000);
    }
}

#[test]
fn info_tells_storage_compression_and_counts() {
    let info = |bag: &str| {
        let mut c = bin();
        c.args(["log", "info", &fx(bag)]);
        runs(c)
    };
    for (bag, storage, chunks) in [
        ("zstd.mcap", "mcap", Some("zstd")),
        ("lz4.mcap", "mcap", Some("lz4")),
        ("plain.mcap", "mcap", Some("none")),
        ("db3", "sqlite3", None),
    ] {
        let text = info(bag);
        assert!(text.contains(&format!("storage: {storage}\n")), "{text}");
        if let Some(kind) = chunks {
            let line = text.lines().find(|l| l.starts_with("chunks: ")).unwrap();
            let n = line.split_whitespace().nth(1).unwrap();
            assert!(line.ends_with(&format!("({kind}: {n})")), "{line}");
        }
        // counts as the script wrote them
        assert!(
            text.contains(
                "  /joint_states | type sensor_msgs/msg/JointState | count 30 | serialization cdr"
            ),
            "{text}"
        );
        assert!(
            text.contains("  /tf | type tf2_msgs/msg/TFMessage | count 15 |"),
            "{text}"
        );
        assert!(text.contains("start: 1700000000 s\n"), "{text}");
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.mcap");
    std::fs::write(&p, "t_s\n1\n").unwrap();
    let mut c = bin();
    c.args(["log", "info", p.to_str().unwrap()]);
    let err = fails(c, 1);
    assert!(
        err.contains("is neither an MCAP file nor a rosbag2 SQLite"),
        "{err}"
    );
}

#[test]
fn a_file_cut_off_exports_what_comes_before_the_cut() {
    let cut: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fx("expected/cut.json")).unwrap()).unwrap();
    let whole = cut["messages_in_whole_chunks"].as_u64().unwrap() as usize;
    let out = bin()
        .args([
            "log",
            "export",
            &fx("cut.mcap"),
            "-t",
            "/joint_states",
            "-m",
            MODEL,
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cut off") && err.contains("before the cut"),
        "{err}"
    );
    let rows = table(&String::from_utf8(out.stdout).unwrap());
    let all = table(&expected("joints"));
    // the header, then a row for every message before the cut but the first (one leg only)
    assert!(rows.len() >= whole, "{} rows, {whole} messages", rows.len());
    assert!(rows.len() < all.len());
    let text: String = rows.iter().map(|r| r.join(",") + "\n").collect();
    let prefix: String = all[..rows.len()]
        .iter()
        .map(|r| r.join(",") + "\n")
        .collect();
    assert_same(&text, &prefix);
    let mut c = bin();
    c.args(["log", "info", &fx("cut.mcap")]);
    let out = c.output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cut off"));
}

#[test]
fn a_crc_mismatch_is_one_message_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("j.csv");
    let mut c = bin();
    c.args([
        "log",
        "export",
        &fx("crc.mcap"),
        "-t",
        "/joint_states",
        "-m",
        MODEL,
        "-o",
    ])
    .arg(&o);
    let err = fails(c, 1);
    assert!(err.to_lowercase().contains("crc"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!o.exists());
}

#[test]
fn field_faults_of_a_joint_topic() {
    let out = bin()
        .args([
            "log",
            "export",
            &fx("faults.mcap"),
            "-t",
            "/joint_states",
            "-m",
            MODEL,
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_same(&String::from_utf8(out.stdout).unwrap(), &expected("faults"));
    for told in [
        "older than the row before them (the first at message 6)",
        "have the same t_s",
        "repeat the one before them in every field",
        "1 NaN positions",
        "2 messages without positions",
    ] {
        assert!(err.contains(told), "{told}: {err}");
    }
}

#[test]
fn two_types_unknown_joints_and_missing_topics() {
    let bag = fx("faults.mcap");
    let mut c = bin();
    c.args(["log", "export", &bag, "-t", "/two"]);
    let err = fails(c, 1);
    assert!(
        err.contains("two types, geometry_msgs/msg/PoseStamped and geometry_msgs/msg/PointStamped")
            && err.contains("--type"),
        "{err}"
    );
    let out = export(&bag, "/two", &["--type", "geometry_msgs/msg/PointStamped"]);
    assert_eq!(
        out.lines().next(),
        Some("t_s,header.stamp_s,point.x,point.y,point.z")
    );
    let out = export(&bag, "/two", &["--type", "geometry_msgs/PoseStamped"]);
    assert_eq!(out.lines().nth(1), Some("1700000010,1,2,3,1,0,0,0"));

    let mut c = bin();
    c.args(["log", "export", &bag, "-t", "/unknown_joint", "-m", MODEL]);
    let err = fails(c, 1);
    assert!(err.contains("joint 'gripper' is not in the model"), "{err}");
    let out = bin()
        .args([
            "log",
            "export",
            &bag,
            "-t",
            "/unknown_joint",
            "-m",
            MODEL,
            "--ignore-unknown",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("left out: gripper"));
    assert_eq!(String::from_utf8(out.stdout).unwrap().lines().count(), 2);

    let mut c = bin();
    c.args(["log", "export", &bag, "-t", "/joint_state", "-m", MODEL]);
    let err = fails(c, 1);
    assert!(
        err.contains("no such topic") && err.contains("/joint_states (sensor_msgs/msg/JointState)"),
        "{err}"
    );
    let mut c = bin();
    c.args(["log", "export", &fx("db3"), "-t", "/nope"]);
    let err = fails(c, 1);
    assert!(
        err.contains("/camera/info (sensor_msgs/msg/CameraInfo)"),
        "{err}"
    );
    // a JointState needs the model
    let mut c = bin();
    c.args(["log", "export", &bag, "-t", "/joint_states"]);
    let err = fails(c, 2);
    assert!(err.contains("needs the robot model (-m)"), "{err}");
}

/// `fk --mcap`: the transforms on `/tf`, chained from the trunk, put each wheel where `fk`'s
/// table does; `/robot_description` holds the model's URDF.
#[test]
fn fk_writes_the_frames_to_mcap() {
    use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
    use tarantula::log::cdr::{self, Value};
    let dir = tempfile::tempdir().unwrap();
    let joints = dir.path().join("joints.csv");
    let joint_table = export(&fx("zstd.mcap"), "/joint_states", &["-m", MODEL]);
    std::fs::write(&joints, &joint_table).unwrap();
    let stamps: Vec<&str> = joint_table
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    let mcap = dir.path().join("fk.mcap");
    let mut c = bin();
    c.args([
        "fk",
        "-m",
        MODEL,
        joints.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
    ]);
    let poses = table(&runs(c));

    let bag = tarantula::log::Bag::open(mcap.to_str().unwrap()).unwrap();
    struct Grab {
        channels: Vec<tarantula::log::Channel>,
        messages: Vec<(usize, u64, Vec<u8>)>,
    }
    impl tarantula::log::Visit for Grab {
        fn channel(&mut self, c: &tarantula::log::Channel) -> tarantula::Result<()> {
            self.channels.push(c.clone());
            Ok(())
        }
        fn message(&mut self, c: usize, t: u64, d: &[u8]) -> tarantula::Result<()> {
            self.messages.push((c, t, d.to_vec()));
            Ok(())
        }
    }
    let mut g = Grab {
        channels: Vec::new(),
        messages: Vec::new(),
    };
    assert!(bag.read(&mut g, false).unwrap().is_empty());
    let topics: Vec<&str> = g.channels.iter().map(|c| c.topic.as_str()).collect();
    assert_eq!(topics, ["/robot_description", "/tf"]);
    assert!(
        g.channels
            .iter()
            .all(|c| c.schema_encoding == "ros2msg" && !c.schema.is_empty())
    );
    let tree =
        tarantula::log::schema::expand("std_msgs/msg/String", &g.channels[0].schema).unwrap();
    let mut items = Vec::new();
    cdr::decode(&tree, &g.messages[0].2, &mut items).unwrap();
    let Value::Text(a, b) = items[0].value else {
        panic!()
    };
    let urdf = cdr::text(&g.messages[0].2, a, b).unwrap();
    assert!(urdf.contains("<joint name=\"leg1_theta1\""));

    let tf =
        tarantula::log::schema::expand("tf2_msgs/msg/TFMessage", &g.channels[1].schema).unwrap();
    let tf_messages: Vec<_> = g.messages.iter().filter(|m| m.0 == 1).collect();
    assert_eq!(tf_messages.len(), poses.len() - 1);
    let col = |name: &str| poses[0].iter().position(|h| h == name).unwrap();
    assert_eq!(stamps.len(), tf_messages.len());
    for ((row, m), stamp) in poses.iter().skip(1).zip(&tf_messages).zip(&stamps) {
        // log time = the input's t_s as written, to the nanosecond (1700000001.100000123,
        // which no float holds: the table's t_s is the float nearest it)
        assert_eq!(tarantula::log::seconds_text(m.1 as i64), *stamp);
        let t: f64 = row[0].parse().unwrap();
        assert_eq!(t, stamp.parse::<f64>().unwrap());
        cdr::decode(&tf, &m.2, &mut items).unwrap();
        let mut frames: std::collections::HashMap<String, (String, Isometry3<f64>)> =
            Default::default();
        let (mut parent, mut child, mut v) = (String::new(), String::new(), Vec::new());
        for it in &items {
            let path = &tf.nodes[it.node as usize].path;
            match it.value {
                Value::Text(a, b) if path == "transforms.header.frame_id" => {
                    parent = cdr::text(&m.2, a, b).unwrap().into()
                }
                Value::Text(a, b) if path == "transforms.child_frame_id" => {
                    child = cdr::text(&m.2, a, b).unwrap().into()
                }
                Value::Float(x) => {
                    v.push(x);
                    if v.len() == 7 {
                        let iso = Isometry3::from_parts(
                            Translation3::new(v[0], v[1], v[2]),
                            UnitQuaternion::from_quaternion(Quaternion::new(
                                v[6], v[3], v[4], v[5],
                            )),
                        );
                        frames.insert(child.clone(), (parent.clone(), iso));
                        v.clear();
                    }
                }
                _ => {}
            }
        }
        for leg in ["leg1", "leg2", "leg3", "leg4"] {
            let mut pose = Isometry3::identity();
            let mut f = leg.to_string();
            while let Some((p, iso)) = frames.get(&f) {
                pose = iso * pose;
                f = p.clone();
            }
            assert_eq!(f, "trunk");
            let p = pose.translation.vector;
            for (k, axis) in ["x_m", "y_m", "z_m"].iter().enumerate() {
                let want: f64 = row[col(&format!("{leg}.{axis}"))].parse().unwrap();
                assert!(
                    (p[k] - want).abs() < 1e-9,
                    "{leg} {axis}: {} vs {want}",
                    p[k]
                );
            }
        }
    }
    assert!(Path::new(&mcap).exists());
}

/// A long export draws a progress bar on a terminal (util-linux's `script` gives it one),
/// none with `--quiet` or on a pipe.
#[cfg(unix)]
#[test]
fn a_long_export_shows_a_progress_bar_on_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let joints = dir.path().join("joints.csv");
    let mut text = String::from("t_s,leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n");
    for k in 0..300_000 {
        text += &format!("{},{},0.2,-30,{}\n", k as f64 * 1e-3, k % 180, k % 360);
    }
    std::fs::write(&joints, text).unwrap();
    let bag = dir.path().join("fk.mcap");
    let mut c = bin();
    c.args([
        "fk",
        "-m",
        MODEL,
        "--legs",
        "leg1",
        "-o",
        "/dev/null",
        "--mcap",
    ])
    .arg(&bag)
    .arg(&joints);
    runs(c);
    let bin = env!("CARGO_BIN_EXE_tarantula");
    let args = format!(
        "'{bin}' log export '{}' -t /tf --parent trunk --child leg1_link1 -o /dev/null",
        bag.display()
    );
    let terminal = |extra: &str| {
        let run = std::process::Command::new("script")
            .args(["-qec", &format!("{args}{extra}"), "/dev/null"])
            .env("TERM", "xterm")
            .env("COLUMNS", "100")
            .output()
            .unwrap();
        assert!(run.status.success());
        String::from_utf8_lossy(&run.stdout).to_string()
    };
    let shown = terminal("");
    assert!(
        shown.contains("log export") && shown.contains('\u{1b}') && shown.contains('/'),
        "{shown:?}"
    );
    assert_eq!(terminal(" -q"), "");
    let piped = std::process::Command::new("sh")
        .args(["-c", &args])
        .output()
        .unwrap();
    assert!(piped.status.success() && piped.stderr.is_empty());
}

/// The counts a bag's indexes give without reading the messages (an MCAP summary's
/// statistics, as the independent writers wrote them; SQLite's count) are the counts of a
/// full read, topic by topic; a file cut off before its summary has none.
#[test]
fn counts_from_the_indexes_are_the_counts_of_a_full_read() {
    use tarantula::log::{Bag, info};
    for name in BAGS
        .iter()
        .copied()
        .chain(["camera/cam.mcap", "camera/db3"])
    {
        let bag = Bag::open(&fx(name)).unwrap();
        let read = info::gather(&bag, &mut |_| {}).unwrap();
        let mut full: Vec<(String, u64)> = read
            .channels
            .iter()
            .zip(&read.counts)
            .map(|(c, n)| (c.topic.clone(), *n))
            .collect();
        let mut indexed: Vec<(String, u64)> = bag
            .counts()
            .unwrap_or_else(|| panic!("{name}: no counts"))
            .into_iter()
            .map(|(t, _, n)| (t, n))
            .collect();
        full.sort();
        indexed.sort();
        assert_eq!(indexed, full, "{name}");
        assert!(full.iter().any(|(_, n)| *n > 0), "{name}");
    }
    assert!(Bag::open(&fx("cut.mcap")).unwrap().counts().is_none());
    let camera = Bag::open(&fx("camera/cam.mcap")).unwrap();
    let frames = std::fs::read_to_string(fx("camera/stamps.csv"))
        .unwrap()
        .lines()
        .count() as u64
        - 1;
    let count = |t| tarantula::log::camera::image_count(&camera, t);
    assert_eq!(count(Some("/camera/image_raw")), Some(frames));
    assert_eq!(count(Some("/no/such/topic")), None);
    // several image topics and none named: which one is read is not known
    assert_eq!(count(None), None);
}
