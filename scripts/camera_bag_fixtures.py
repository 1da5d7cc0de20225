#!/usr/bin/env python3
"""Writes the camera bags the `track` bag tests read, and reads back an MCAP `track poses` wrote.

Three frames of a wall of four markers are rendered by `tarantula track render` (a 240 x 180
camera, no noise: small files) into tests/fixtures/log/camera/frames/, the same frames are
encoded as JPEG files by OpenCV into frames_jpeg/, and the frames go into bags written by
independent writers: Foxglove's `mcap-ros2-support` (cam.mcap: sensor_msgs/msg/Image as
mono8, rgb8, bgr8 with padded rows and mono16, CompressedImage as PNG and JPEG, CameraInfo)
and `rosbags` (a rosbag2 SQLite folder, db3/: mono8 and CameraInfo), with header stamps
apart from the log times. faults.mcap holds what the readers refuse: an unsupported
encoding, truncated pixel data, a CameraInfo with an all-zero K, a topic of another type.

    python3 -m venv venv && venv/bin/pip install rosbags mcap-ros2-support opencv-contrib-python-headless
    venv/bin/python scripts/camera_bag_fixtures.py --tarantula target/release/tarantula
    venv/bin/python scripts/camera_bag_fixtures.py --check-poses-mcap poses.mcap poses.csv

Running it again writes the same files.
"""

import argparse
import csv
import math
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
from mcap.writer import CompressionType

sys.path.insert(0, str(Path(__file__).resolve().parent))
from log_fixtures import NS, header, write_db3, write_mcap  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "fixtures" / "log" / "camera"
T0 = 1_700_000_000 * NS
# the frames' header stamps: 1/15 s apart, exact in microseconds
STAMPS = [T0 + 500_000_000 + k * 66_667_000 for k in range(3)]
# the log times: 3 ms after each stamp (a recorder's delay)
LOG_DELAY = 3_000_000

CAMERA_YML = """%YAML:1.0
---
image_width: 240
image_height: 180
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 240.0, 0., 119.5,
       0., 240.0, 89.5,
       0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.05, 0.02, 0.0, 0.0, 0.0 ]
"""
K = [240.0, 0.0, 119.5, 0.0, 240.0, 89.5, 0.0, 0.0, 1.0]
D = [-0.05, 0.02, 0.0, 0.0, 0.0]


def render(tarantula):
    """The frames, rendered by the toolkit from true poses looking at the wall."""
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "camera.yml").write_text(CAMERA_YML)
    rows = ["frame,t_s,x_m,y_m,z_m,qw,qx,qy,qz"]
    for k in range(3):
        q = [0.0, 1.0, 0.02 * k - 0.02, 0.01 * k]
        n = math.sqrt(sum(v * v for v in q))
        q = [v / n for v in q]
        rows.append(f"{k},{k * 0.1},{0.30 + 0.02 * k:.4f},{-0.34 + 0.01 * k:.4f},"
                    f"{0.9 + 0.05 * k:.4f}," + ",".join(f"{v:.6f}" for v in q))
    (OUT / "truth_in.csv").write_text("\n".join(rows) + "\n")
    track = [tarantula, "track"]
    subprocess.run(track + ["markers", "--ids", "0-3", "--cols", "2", "--gap-mm", "150",
                            "-o", str(OUT / "wall.svg"), "--map", str(OUT / "map.json")],
                   check=True)
    (OUT / "wall.svg").unlink()
    subprocess.run(track + ["render", "-c", str(OUT / "camera.yml"), "-m", str(OUT / "map.json"),
                            "-p", str(OUT / "truth_in.csv"), "-o", str(OUT / "frames"),
                            "--noise", "0"], check=True)
    (OUT / "truth_in.csv").unlink()


def image_msg(ns, frame, encoding, pixels, step=None):
    h, w = pixels.shape[:2]
    data = pixels.tobytes()
    row = len(data) // h
    step = step or row
    if step > row:  # padded rows
        data = b"".join(data[y * row:(y + 1) * row] + b"\xee" * (step - row) for y in range(h))
    return {"header": header(ns, frame), "height": h, "width": w, "encoding": encoding,
            "is_bigendian": 0, "step": step, "data": data}


def compressed_msg(ns, frame, fmt, data):
    return {"header": header(ns, frame), "format": fmt, "data": data}


def camera_info(ns, k=K):
    return {"header": header(ns, "camera"), "height": 180, "width": 240,
            "distortion_model": "plumb_bob", "d": D, "k": k,
            "r": [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], "p": k[:3] + [0.0] + k[3:6] + [0.0] + k[6:] + [0.0],
            "binning_x": 0, "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False}}


IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
INFO = "sensor_msgs/msg/CameraInfo"


def write_bags():
    frames = sorted((OUT / "frames").glob("frame_*.png"))
    grey = [cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in frames]
    jpeg_dir = OUT / "frames_jpeg"
    jpeg_dir.mkdir(exist_ok=True)
    jpegs = []
    for f, g in zip(frames, grey):
        ok, data = cv2.imencode(".jpg", g, [cv2.IMWRITE_JPEG_QUALITY, 90])
        assert ok
        (jpeg_dir / (f.stem + ".jpg")).write_bytes(data.tobytes())
        jpegs.append(data.tobytes())
    msgs = []
    for k, (f, g) in enumerate(zip(frames, grey)):
        ns = STAMPS[k]
        log = ns + LOG_DELAY
        rgb = np.dstack([g, g, g])
        msgs += [
            ("/camera/camera_info", INFO, log, camera_info(ns)),
            ("/camera/image_raw", IMAGE, log, image_msg(ns, "camera", "mono8", g)),
            ("/camera/image_rgb", IMAGE, log, image_msg(ns, "camera", "rgb8", rgb)),
            # bgr8 with rows padded to 8 bytes more than their pixels
            ("/camera/image_bgr", IMAGE, log,
             image_msg(ns, "camera", "bgr8", rgb, step=3 * g.shape[1] + 8)),
            # 16 bits: the grey level in the high byte, noise in the low one
            ("/camera/image_mono16", IMAGE, log,
             image_msg(ns, "camera", "mono16",
                       (g.astype("<u2") << 8) | np.uint16(0x5a))),
            ("/camera/image/compressed", COMPRESSED, log,
             compressed_msg(ns, "camera", "png", f.read_bytes())),
            ("/camera/jpeg/compressed", COMPRESSED, log,
             compressed_msg(ns, "camera", "jpeg", jpegs[k])),
        ]
    write_mcap(OUT / "cam.mcap", msgs, CompressionType.ZSTD, chunk_size=1 << 16)
    raw = [m for m in msgs if m[0] in ("/camera/image_raw", "/camera/camera_info")]
    write_db3(OUT / "db3", raw)
    g = grey[0]
    faults = [
        ("/camera/yuv", IMAGE, T0, image_msg(T0, "camera", "yuv422", np.dstack([g, g])[:, :, :2])),
        ("/camera/cut", IMAGE, T0,
         {**image_msg(T0, "camera", "mono8", g), "data": g.tobytes()[: g.size // 2]}),
        ("/camera/camera_info", INFO, T0, camera_info(T0, [0.0] * 9)),
        ("/camera/tiff/compressed", COMPRESSED, T0, compressed_msg(T0, "camera", "tiff", b"II*\0")),
    ]
    write_mcap(OUT / "faults.mcap", faults, CompressionType.ZSTD)
    with open(OUT / "stamps.csv", "w") as f:
        f.write("frame,t_s,log_t_s\n")
        for k, ns in enumerate(STAMPS):
            f.write(f"{k},{seconds(ns)},{seconds(ns + LOG_DELAY)}\n")
    for p in sorted(OUT.rglob("*")):
        if p.is_file():
            print(f"{p.relative_to(ROOT)}: {p.stat().st_size} bytes")


def seconds(ns):
    s, f = divmod(ns, NS)
    return str(s) if f == 0 else f"{s}.{f:09d}".rstrip("0")


def check_poses_mcap(path, table):
    """Reads an MCAP file `track poses --mcap` wrote with mcap-ros2-support: its PoseStamped
    and /tf messages must be the located rows of the table, to the bit, stamped the rows' t_s
    to the nanosecond."""
    from mcap_ros2.reader import read_ros2_messages
    rows = [r for r in csv.DictReader(open(table)) if r["status"] == "ok"]
    poses, tfs = [], []
    for m in read_ros2_messages(path):
        if m.channel.topic == "/tf":
            tfs.append(m.ros_msg)
        else:
            poses.append((m.channel.topic, m.ros_msg))
    if len(poses) != len(rows) or len(tfs) != len(rows):
        sys.exit(f"{path}: {len(poses)} poses and {len(tfs)} /tf messages for {len(rows)} rows")
    worst = 0.0
    for r, (topic, p), tf in zip(rows, poses, tfs):
        t = seconds(p.header.stamp.sec * NS + p.header.stamp.nanosec)
        if t != r["t_s"]:
            sys.exit(f"{path}: stamp {t} for t_s {r['t_s']}")
        (tr,) = tf.transforms
        if (p.header.frame_id, tr.header.frame_id) != ("map", "map"):
            sys.exit(f"{path}: frames {p.header.frame_id}, {tr.header.frame_id}")
        pos, o = p.pose.position, p.pose.orientation
        got = [pos.x, pos.y, pos.z, o.w, o.x, o.y, o.z]
        tt, tq = tr.transform.translation, tr.transform.rotation
        got_tf = [tt.x, tt.y, tt.z, tq.w, tq.x, tq.y, tq.z]
        want = [float(r[c]) for c in ("x_m", "y_m", "z_m", "qw", "qx", "qy", "qz")]
        worst = max([worst] + [abs(a - b) for a, b in zip(got + got_tf, want + want)])
    if worst > 0:
        sys.exit(f"{path}: differs from {table} by {worst}")
    print(f"{path}: {len(poses)} PoseStamped on {poses[0][0]} and {len(tfs)} /tf "
          f"{tfs[0].transforms[0].header.frame_id} -> {tfs[0].transforms[0].child_frame_id}, "
          f"equal to the {len(rows)} located rows of {table}")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tarantula", default="tarantula", help="the toolkit's program")
    ap.add_argument("--check-poses-mcap", nargs=2, metavar=("MCAP", "CSV"),
                    help="read back an MCAP file `track poses --mcap` wrote, against its table")
    a = ap.parse_args()
    if a.check_poses_mcap:
        return check_poses_mcap(*a.check_poses_mcap)
    render(a.tarantula)
    write_bags()
    return 0


if __name__ == "__main__":
    sys.exit(main())
