//! ROS `camera_info` YAML (what `camera_calibration` and `camera_info_manager` write):
//! `image_width`, `image_height`, `camera_name`, `camera_matrix: {rows, cols, data}`,
//! `distortion_model` (`plumb_bob`: k1 k2 p1 p2 k3; `rational_polynomial`: 8 coefficients),
//! `distortion_coefficients`, `rectification_matrix`, `projection_matrix`.

use super::file_storage::num;
use super::model::Camera;
use tarantula::error::{Error, Location, Result};

/// Whether a camera file's text is camera_info YAML: no `%YAML` directive (OpenCV's
/// FileStorage files have one) and a `distortion_model` key.
pub fn is_camera_info(text: &str) -> bool {
    !text.starts_with("%YAML") && text.lines().any(|l| l.starts_with("distortion_model:"))
}

/// Parses camera_info YAML text; `path` names the file in messages.
pub fn parse(path: &str, text: &str) -> Result<Camera> {
    let at = |key: &str| Location::file(path).at_field(key);
    // Top-level keys and the text of their block (the rest of the line and indented lines).
    let mut blocks: Vec<(String, u64, String)> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let content = line.split('#').next().unwrap_or("");
        if content.trim().is_empty() {
            continue;
        }
        if !content.starts_with([' ', '\t']) {
            let Some((key, rest)) = content.split_once(':') else {
                return Err(Error::input(
                    Location::file(path).at_line(i as u64 + 1),
                    format!("expected 'key: value', found '{}'", content.trim()),
                ));
            };
            blocks.push((key.trim().to_string(), i as u64 + 1, rest.to_string()));
        } else if let Some(last) = blocks.last_mut() {
            last.2.push('\n');
            last.2.push_str(content);
        }
    }
    let block = |key: &str| blocks.iter().find(|b| b.0 == key);
    let integer = |key: &str| -> Result<Option<u32>> {
        match block(key) {
            None => Ok(None),
            Some((_, _, v)) => v
                .trim()
                .parse::<u32>()
                .ok()
                .filter(|&n| n > 0)
                .map(Some)
                .ok_or_else(|| {
                    Error::input(
                        at(key),
                        format!("expected a positive integer, found '{}'", v.trim()),
                    )
                }),
        }
    };
    // A matrix block: `rows`, `cols` and `data: [...]` (flow list, possibly over lines).
    let matrix = |key: &str| -> Result<(usize, usize, Vec<f64>)> {
        let (_, _, body) = block(key).ok_or_else(|| Error::input(at(key), "missing"))?;
        let field = |name: &str| -> Option<&str> {
            let start = body.find(&format!("{name}:"))? + name.len() + 1;
            Some(&body[start..])
        };
        let count = |name: &str| -> Result<usize> {
            field(name)
                .and_then(|v| v.lines().next())
                .and_then(|v| v.trim().parse::<usize>().ok())
                .ok_or_else(|| Error::input(at(&format!("{key}.{name}")), "expected a count"))
        };
        let (rows, cols) = (count("rows")?, count("cols")?);
        let data = field("data")
            .and_then(|v| {
                let open = v.find('[')?;
                let close = v.find(']')?;
                (open < close).then(|| &v[open + 1..close])
            })
            .ok_or_else(|| Error::input(at(&format!("{key}.data")), "expected a list [ ... ]"))?;
        let values = data
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| {
                s.trim().parse::<f64>().map_err(|_| {
                    Error::input(
                        at(&format!("{key}.data")),
                        format!("'{}': expected a number", s.trim()),
                    )
                })
            })
            .collect::<Result<Vec<f64>>>()?;
        if values.len() != rows * cols {
            return Err(Error::input(
                at(&format!("{key}.data")),
                format!("{} numbers for a {rows} x {cols} matrix", values.len()),
            ));
        }
        Ok((rows, cols, values))
    };
    let (r, c, k) = matrix("camera_matrix")?;
    if (r, c) != (3, 3) {
        return Err(Error::input(
            at("camera_matrix"),
            format!("{r} x {c} matrix: expected 3 x 3"),
        ));
    }
    let model = block("distortion_model")
        .map(|b| b.2.trim().trim_matches('"').to_string())
        .unwrap_or_default();
    let (_, _, d) = matrix("distortion_coefficients")?;
    let size = match (integer("image_width")?, integer("image_height")?) {
        (Some(w), Some(h)) => Some((w, h)),
        (None, None) => None,
        _ => {
            return Err(Error::input(
                at("image_height"),
                "give both image_width and image_height or neither",
            ));
        }
    };
    from_parts(path, &model, &k, &d, size)
}

/// The camera of a camera_info's parts (as YAML or a `sensor_msgs/msg/CameraInfo` message
/// gives them): its distortion model, camera matrix (row-major), coefficients and image size;
/// `path` names where they come from. An all-zero matrix (an uncalibrated camera's) is refused.
pub fn from_parts(
    path: &str,
    model: &str,
    k: &[f64],
    d: &[f64],
    size: Option<(u32, u32)>,
) -> Result<Camera> {
    let at = |key: &str| Location::file(path).at_field(key);
    if !k.is_empty() && k.iter().all(|&v| v == 0.0) {
        return Err(Error::input(
            at("camera_matrix"),
            "all zeros: the camera is not calibrated",
        ));
    }
    let expected = match model {
        "plumb_bob" => 5,
        "rational_polynomial" => 8,
        other => {
            return Err(Error::input(
                at("distortion_model"),
                format!("'{other}': expected plumb_bob or rational_polynomial"),
            ));
        }
    };
    if d.len() != expected {
        return Err(Error::input(
            at("distortion_coefficients"),
            format!("{} coefficients: {model} has {expected}", d.len()),
        ));
    }
    let mut cam = Camera::from_matrix(path, k, d)?;
    cam.size = size;
    Ok(cam)
}

/// The camera as camera_info YAML (`plumb_bob` for 4 or 5 coefficients, padded to 5;
/// `rational_polynomial` for 8), rectification the identity, projection `[K | 0]`.
pub fn to_yaml(camera: &Camera, name: &str) -> String {
    let (w, h) = camera.size.unwrap_or((0, 0));
    let (model, n) = if camera.n_dist == 8 {
        ("rational_polynomial", 8)
    } else {
        ("plumb_bob", 5)
    };
    let list = |v: &[f64]| v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ");
    let k = [
        camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0,
    ];
    let p = [
        camera.fx, 0.0, camera.cx, 0.0, 0.0, camera.fy, camera.cy, 0.0, 0.0, 0.0, 1.0, 0.0,
    ];
    let eye = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    format!(
        "image_width: {w}\nimage_height: {h}\ncamera_name: {name}\n\
         camera_matrix:\n  rows: 3\n  cols: 3\n  data: [{}]\n\
         distortion_model: {model}\n\
         distortion_coefficients:\n  rows: 1\n  cols: {n}\n  data: [{}]\n\
         rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [{}]\n\
         projection_matrix:\n  rows: 3\n  cols: 4\n  data: [{}]\n",
        list(&k),
        list(&camera.dist[..n]),
        list(&eye),
        list(&p)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A camera_info file as ROS's camera_calibration writes it.
    const ROS: &str = "image_width: 640\nimage_height: 480\ncamera_name: narrow_stereo\n\
camera_matrix:\n  rows: 3\n  cols: 3\n  data: [628.158, 0, 324.099,\n         0, 628.156, 260.908,\n         0, 0, 1]\n\
distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0.0995485, -0.206384, 0.00754589, 0.00336531, 0]\n\
rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n\
projection_matrix:\n  rows: 3\n  cols: 4\n  data: [628.158, 0, 324.099, 0, 0, 628.156, 260.908, 0, 0, 0, 1, 0]\n";

    #[test]
    fn reads_ros_camera_info_like_the_opencv_file_and_writes_it_back() {
        assert!(is_camera_info(ROS));
        let c = parse("ros.yaml", ROS).unwrap();
        // The same camera as OpenCV's tutorial file, which holds these numbers.
        let cv = Camera::load("data/real/tutorial_camera_params.yml").unwrap();
        assert_eq!(
            (c.fx, c.fy, c.cx, c.cy, c.dist, c.n_dist),
            (cv.fx, cv.fy, cv.cx, cv.cy, cv.dist, cv.n_dist)
        );
        assert_eq!(c.size, Some((640, 480)));
        let back = parse("back.yaml", &to_yaml(&c, "cam")).unwrap();
        assert_eq!(back, c);
        let e = parse("f.yaml", &ROS.replace("plumb_bob", "equidistant"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'distortion_model': 'equidistant': expected plumb_bob"),
            "{e}"
        );
        let e = parse(
            "f.yaml",
            &ROS.replace("628.158, 0, 324.099,\n", "inf, 0, 324.099,\n"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("'camera_matrix'") && e.contains("finite fx"),
            "{e}"
        );
        let e = parse("f.yaml", &ROS.replace("cols: 5", "cols: 4"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("5 numbers for a 1 x 4 matrix"), "{e}");
    }
}
