#!/usr/bin/env python3
"""Writes the ROS 2 bags the `log` tests read, and the tables expected from them.

The bags are written by independent writers: Foxglove's `mcap-ros2-support` (MCAP files with
zstd, lz4 or no chunk compression; it also encodes the CDR of every message) and `rosbags`
(rosbag2 SQLite folders, message definitions from its own type store). The expected tables
follow the rules `tarantula log export` documents, computed here in plain Python.

    python3 -m venv venv && venv/bin/pip install rosbags mcap-ros2-support
    venv/bin/python scripts/log_fixtures.py            # writes tests/fixtures/log/
    venv/bin/python scripts/log_fixtures.py --check-mcap FILE   # reads back an MCAP `fk` wrote

Everything is seeded: running it again writes the same files.
"""

import argparse
import json
import math
import random
import shutil
import sqlite3
import struct
import sys
from pathlib import Path

from mcap.writer import CompressionType
from mcap_ros2._dynamic import serialize_dynamic
from mcap_ros2.writer import Writer as McapRos2Writer
from rosbags.rosbag2 import StoragePlugin, Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "fixtures" / "log"
MODEL = ROOT / "data" / "tarantula.json"
T0 = 1_700_000_000  # s
NS = 1_000_000_000

CUSTOM = "tarantula_test/msg/Sample"
CUSTOM_TEXT = """# a type no toolkit knows: the bag's own definition is all there is
float32[3] v
int64 count
uint8 flag
string label
geometry_msgs/Point[] pts
builtin_interfaces/Time when
int32 LIMIT=5
"""

typestore = get_typestore(Stores.ROS2_HUMBLE)
typestore.register(get_types_from_msg(CUSTOM_TEXT, CUSTOM))


def definition(msgtype):
    """The ros2msg definition (with the types it uses) that a bag carries."""
    if msgtype == CUSTOM:
        point, _ = typestore.generate_msgdef("geometry_msgs/msg/Point", ros_version=2)
        time, _ = typestore.generate_msgdef("builtin_interfaces/msg/Time", ros_version=2)
        sep = "=" * 80 + "\n"
        return (CUSTOM_TEXT + sep + "MSG: geometry_msgs/Point\n" + point
                + sep + "MSG: builtin_interfaces/Time\n" + time)
    text, _ = typestore.generate_msgdef(msgtype, ros_version=2)
    return text


_encoders = {}


def encode(msgtype, msg):
    """CDR bytes of `msg` (a dict) by mcap-ros2-support's encoder."""
    if msgtype not in _encoders:
        _encoders[msgtype] = serialize_dynamic(msgtype, definition(msgtype))[msgtype]
    return _encoders[msgtype](msg)


def stamp(ns):
    return {"sec": ns // NS, "nanosec": ns % NS}


def header(ns, frame=""):
    return {"stamp": stamp(ns), "frame_id": frame}


def seconds(ns):
    """t_s as the toolkit writes it: exact decimal seconds."""
    s, f = divmod(ns, NS)
    return str(s) if f == 0 else f"{s}.{f:09d}".rstrip("0")


# ---------------------------------------------------------------- the model's joints

model = json.loads(MODEL.read_text())
JOINTS = []  # (leg.joint, kind, min SI, max SI)
for leg in model["legs"]:
    for j in leg["joints"]:
        rev = j["kind"] == "revolute"
        lo = j.get("min_deg", -180) if rev else j.get("min_m", 0)
        hi = j.get("max_deg", 180) if rev else j.get("max_m", 1)
        k = math.pi / 180 if rev else 1.0
        JOINTS.append((f"{leg['name']}.{j['name']}", rev, lo * k, hi * k))
NAMES = [j[0] for j in JOINTS]
DEPENDENT = {c["joint"]: c for c in model["constraints"]}


def urdf_name(name):
    return name.replace(".", "_", 1)


def joint_header():
    return ["t_s"] + [n + ("_deg" if rev else "_m") for n, rev, _, _ in JOINTS]


def joint_row(ns, q):
    out = [seconds(ns)]
    for (n, rev, _, _), v in zip(JOINTS, q):
        out.append(repr(math.degrees(v) if rev else v))
    return out


def fill_constraints(q, given):
    """Dependent joints never given follow the model's constraints (psi 0)."""
    q = list(q)
    for name, c in DEPENDENT.items():
        j = NAMES.index(name)
        if not given[j]:
            v = sum(t["gain"] * q[NAMES.index(t["joint"])] for t in c["terms"])
            q[j] = v + math.radians(c.get("offset_deg", 0.0))
    return q


def random_q(rng, k=0):
    """Joint values inside the limits that move smoothly with the message number `k` (the
    random draws only keep the other topics' values as they were)."""
    for _ in JOINTS:
        rng.random()
    return [lo + (hi - lo) * (0.5 + 0.4 * math.sin(0.15 * k + 0.7 * j))
            for j, (_, _, lo, hi) in enumerate(JOINTS)]


class JointTable:
    """The rules of the JointState export, as documented, for the expected tables."""

    def __init__(self):
        self.q = [0.0] * len(JOINTS)
        self.given = [False] * len(JOINTS)
        self.rows = []
        self.last = None

    def message(self, ns, names, positions, to_model):
        if not positions:
            return
        any_value = False
        for n, v in zip(names, positions):
            if math.isnan(v):
                continue
            j = NAMES.index(to_model(n))
            self.q[j] = v
            self.given[j] = True
            any_value = True
        if not any_value:
            return
        if not all(self.given[j] for j, n in enumerate(NAMES) if n not in DEPENDENT):
            return
        q = [a if g else b for a, g, b in zip(self.q, self.given, fill_constraints(self.q, self.given))]
        row = joint_row(ns, q)
        if row == self.last:
            return  # a repeat of the row before: left out
        self.rows.append(row)
        self.last = row


# ---------------------------------------------------------------- poses and quaternions

def random_quaternion(rng):
    q = [rng.gauss(0, 1) for _ in range(4)]
    n = math.sqrt(sum(x * x for x in q))
    return [x / n for x in q]  # x, y, z, w


def canonical(qx, qy, qz, qw):
    """The toolkit's quaternion: normalised, w >= 0 (else the first nonzero part positive)."""
    n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    c = [qw / n, qx / n, qy / n, qz / n]
    lead = next((v for v in c if abs(v) > 1e-12), 1.0)
    s = -1.0 if lead < 0 else 1.0
    return [s * v for v in c]


def pose_row(ns, p, q):
    return [seconds(ns)] + [repr(v) for v in p] + [repr(v) for v in canonical(*q)]


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def qrot(q, v):
    x, y, z, w = q
    p = qmul(qmul(q, [v[0], v[1], v[2], 0.0]), [-x, -y, -z, w])
    return p[:3]


def compose(a, b):
    """(p, q) of frame b given in a, composed after a."""
    pa, qa = a
    pb, qb = b
    r = qrot(qa, pb)
    return [pa[i] + r[i] for i in range(3)], qmul(qa, qb)


# ---------------------------------------------------------------- the main bag's messages

def main_messages():
    """(topic, type, log ns, message dict) in log-time order, and the expected tables."""
    rng = random.Random(28)
    msgs = []
    expected = {}

    # /tf_static first: base_link -> camera
    cam = ([0.1, -0.02, 0.3], random_quaternion(rng))
    ns = T0 * NS
    msgs.append(("/tf_static", "tf2_msgs/msg/TFMessage", ns, {"transforms": [{
        "header": header(ns, "base_link"), "child_frame_id": "camera",
        "transform": {"translation": dict(zip("xyz", cam[0])),
                      "rotation": dict(zip("xyzw", cam[1]))}}]}))

    # /joint_states: URDF names, shuffled, subsets
    table = JointTable()
    for k in range(30):
        ns = (T0 + 1) * NS + k * 100_000_000 + 123
        q = random_q(rng, k)
        if k == 0:
            idx = list(range(0, 4))           # leg1 only: no row yet
        elif k == 1:
            idx = list(range(4, 16))          # the others: rows start
        elif k == 10:
            idx = list(range(8, 12))          # leg3 only: the others held
        else:
            idx = list(range(16))
        rng.shuffle(idx)
        names = [urdf_name(NAMES[i]) for i in idx]
        pos = [q[i] for i in idx]
        table.message(ns, names, pos, lambda n: n.replace("_", ".", 1))
        msgs.append(("/joint_states", "sensor_msgs/msg/JointState", ns + 5_000_000, {
            "header": header(ns), "name": names, "position": pos,
            "velocity": [0.5] * len(idx), "effort": []}))
    expected["joints"] = [joint_header()] + table.rows

    # /joint_states_indep: the independent joints only, by leg.joint names
    table = JointTable()
    indep = [i for i, n in enumerate(NAMES) if n not in DEPENDENT]
    for k in range(5):
        ns = (T0 + 1) * NS + k * 200_000_000
        q = random_q(rng, k)
        names = [NAMES[i] for i in indep]
        pos = [q[i] for i in indep]
        table.message(ns, names, pos, lambda n: n)
        msgs.append(("/joint_states_indep", "sensor_msgs/msg/JointState", ns, {
            "header": header(ns), "name": names, "position": pos, "velocity": [], "effort": []}))
    expected["joints_indep"] = [joint_header()] + table.rows

    # /joint_states_vendor: a vendor's names, mapped by a joint map
    vendor = {f"J{i:02d}": n for i, n in enumerate(NAMES)}
    table = JointTable()
    for k in range(5):
        ns = (T0 + 2) * NS + k * 100_000_000
        q = random_q(rng, k)
        names = list(vendor)
        rng.shuffle(names)
        pos = [q[NAMES.index(vendor[n])] for n in names]
        table.message(ns, names, pos, lambda n: vendor[n])
        msgs.append(("/joint_states_vendor", "sensor_msgs/msg/JointState", ns, {
            "header": header(ns), "name": names, "position": pos, "velocity": [], "effort": []}))
    expected["joints_vendor"] = [joint_header()] + table.rows

    # /pose: PoseStamped
    rows = [["t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"]]
    for k in range(20):
        ns = (T0 + 1) * NS + k * 50_000_000 + 7
        p = [rng.uniform(-2, 2) for _ in range(3)]
        q = random_quaternion(rng)
        msgs.append(("/pose", "geometry_msgs/msg/PoseStamped", ns + 1000, {
            "header": header(ns, "map"),
            "pose": {"position": dict(zip("xyz", p)), "orientation": dict(zip("xyzw", q))}}))
        rows.append(pose_row(ns, p, q))
    expected["pose"] = rows

    # /odom: Odometry
    rows = [rows[0]]
    for k in range(10):
        ns = (T0 + 1) * NS + k * 100_000_000
        p = [rng.uniform(-2, 2) for _ in range(3)]
        q = random_quaternion(rng)
        msgs.append(("/odom", "nav_msgs/msg/Odometry", ns, {
            "header": header(ns, "odom"), "child_frame_id": "base_link",
            "pose": {"pose": {"position": dict(zip("xyz", p)), "orientation": dict(zip("xyzw", q))},
                     "covariance": [0.0] * 36},
            "twist": {"twist": {"linear": {"x": 0, "y": 0, "z": 0}, "angular": {"x": 0, "y": 0, "z": 0}},
                      "covariance": [0.0] * 36}}))
        rows.append(pose_row(ns, p, q))
    expected["odom"] = rows

    # /tf: odom -> base_link and base_link -> arm in each message
    pair = [rows[0]]
    chain = [rows[0]]
    for k in range(15):
        ns = (T0 + 1) * NS + k * 100_000_000 + 999
        base = ([rng.uniform(-2, 2) for _ in range(3)], random_quaternion(rng))
        arm = ([rng.uniform(-1, 1) for _ in range(3)], random_quaternion(rng))
        tfs = []
        for parent, child, (p, q) in [("odom", "base_link", base), ("base_link", "arm", arm)]:
            tfs.append({"header": header(ns, parent), "child_frame_id": child,
                        "transform": {"translation": dict(zip("xyz", p)),
                                      "rotation": dict(zip("xyzw", q))}})
        msgs.append(("/tf", "tf2_msgs/msg/TFMessage", ns, {"transforms": tfs}))
        pair.append(pose_row(ns, *base))
        chain.append(pose_row(ns, *compose(base, cam)))
    expected["tf_pair"] = pair
    expected["tf_chain"] = chain

    # /imu: a type flattened
    rows = None
    for k in range(10):
        ns = (T0 + 1) * NS + k * 10_000_000
        q = random_quaternion(rng)
        av = [rng.uniform(-1, 1) for _ in range(3)]
        la = [rng.uniform(-10, 10) for _ in range(3)]
        cov = [float(i) for i in range(9)]
        msgs.append(("/imu", "sensor_msgs/msg/Imu", ns, {
            "header": header(ns, "imu"), "orientation": dict(zip("xyzw", q)),
            "orientation_covariance": cov, "angular_velocity": dict(zip("xyz", av)),
            "angular_velocity_covariance": cov, "linear_acceleration": dict(zip("xyz", la)),
            "linear_acceleration_covariance": cov}))
        if rows is None:
            head = ["t_s", "header.stamp_s", "orientation.x", "orientation.y", "orientation.z",
                    "orientation.w"]
            head += [f"orientation_covariance.{i}" for i in range(9)]
            head += [f"angular_velocity.{c}" for c in "xyz"]
            head += [f"angular_velocity_covariance.{i}" for i in range(9)]
            head += [f"linear_acceleration.{c}" for c in "xyz"]
            head += [f"linear_acceleration_covariance.{i}" for i in range(9)]
            rows = [head]
        rows.append([seconds(ns), seconds(ns)] + [repr(v) for v in q] + [repr(v) for v in cov]
                    + [repr(v) for v in av] + [repr(v) for v in cov] + [repr(v) for v in la]
                    + [repr(v) for v in cov])
    expected["imu"] = rows

    # /custom: a type only the bag defines
    rows = [["t_s", "v.0", "v.1", "v.2", "count", "flag", "pts.0.x", "pts.0.y", "pts.0.z",
             "pts.1.x", "pts.1.y", "pts.1.z", "when_s"]]
    for k in range(6):
        ns = (T0 + 1) * NS + k * 100_000_000
        v = [float(struct.unpack("f", struct.pack("f", rng.uniform(-1, 1)))[0]) for _ in range(3)]
        pts = [[rng.uniform(-1, 1) for _ in range(3)] for _ in range(2)]
        when = ns + 42
        msgs.append(("/custom", CUSTOM, ns, {
            "v": v, "count": -(2 ** 40) + k, "flag": k % 2, "label": f"sample {k}",
            "pts": [dict(zip("xyz", p)) for p in pts], "when": stamp(when)}))
        rows.append([seconds(ns)] + [repr(x) for x in v] + [str(-(2 ** 40) + k), str(k % 2)]
                    + [repr(x) for p in pts for x in p] + [seconds(when)])
    expected["custom"] = rows

    # /camera/info: one CameraInfo
    ns = (T0 + 1) * NS
    msgs.append(("/camera/info", "sensor_msgs/msg/CameraInfo", ns, {
        "header": header(ns, "camera"), "height": 480, "width": 640,
        "distortion_model": "plumb_bob", "d": [0.1, -0.05, 0.0, 0.0, 0.0],
        "k": [500.0, 0, 320, 0, 500.0, 240, 0, 0, 1], "r": [1.0, 0, 0, 0, 1, 0, 0, 0, 1],
        "p": [500.0, 0, 320, 0, 0, 500.0, 240, 0, 0, 0, 1, 0], "binning_x": 0, "binning_y": 0,
        "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False}}))

    msgs.sort(key=lambda m: m[2])
    return msgs, expected, vendor


def write_mcap(path, msgs, compression, chunk_size=4096, schemas=None):
    """Writes `msgs` with mcap-ros2-support; returns the file's bytes."""
    with open(path, "wb") as f:
        w = McapRos2Writer(f, chunk_size=chunk_size, compression=compression)
        schemas = {}
        for topic, msgtype, ns, msg in msgs:
            if msgtype not in schemas:
                schemas[msgtype] = w.register_msgdef(msgtype, definition(msgtype))
            w.write_message(topic, schemas[msgtype], msg, log_time=ns, publish_time=ns)
        w.finish()
    return Path(path).read_bytes()


def write_db3(folder, msgs):
    """Writes `msgs` as a rosbag2 SQLite folder with rosbags; returns the .db3 path."""
    if folder.exists():
        shutil.rmtree(folder)
    with Rosbag2Writer(folder, version=9, storage_plugin=StoragePlugin.SQLITE3) as w:
        conns = {}
        for topic, msgtype, ns, msg in msgs:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=typestore)
            w.write(conns[topic], ns, encode(msgtype, msg))
    return next(folder.glob("*.db3"))


def write_csv(name, rows):
    (OUT / "expected").mkdir(parents=True, exist_ok=True)
    (OUT / "expected" / f"{name}.csv").write_text("".join(",".join(r) + "\n" for r in rows))


# ---------------------------------------------------------------- field faults

def fault_messages():
    """A JointState topic as logs are in the field, a topic with two types, an unknown joint."""
    rng = random.Random(5)
    msgs = []
    table = JointTable()
    to_model = lambda n: n.replace("_", ".", 1)
    names = [urdf_name(n) for n in NAMES]
    previous = None
    for k in range(24):
        ns = (T0 + 10) * NS + k * 100_000_000
        q = random_q(rng, k)
        pos = list(q)
        n = list(names)
        if k == 5:
            ns -= 350_000_000               # out of time order
        if k == 8:
            ns = (T0 + 10) * NS + 7 * 100_000_000   # the stamp of message 7, other values
        if k == 12:
            ns, n, pos = previous           # the message before, again
        if k == 15:
            pos[5] = float("nan")           # a NaN position: that joint keeps its value
        if k == 18:
            n, pos = [], []                 # empty arrays
        if k == 20:
            pos = []                        # names without positions
        previous = (ns, n, pos)
        table.message(ns, n, pos, to_model)
        msgs.append(("/joint_states", "sensor_msgs/msg/JointState", (T0 + 10) * NS + k * 100_000_000,
                     {"header": header(ns), "name": n, "position": pos, "velocity": [], "effort": []}))
    # a topic with two types
    ns = (T0 + 10) * NS
    msgs.append(("/two", "geometry_msgs/msg/PoseStamped", ns, {
        "header": header(ns), "pose": {"position": {"x": 1, "y": 2, "z": 3},
                                       "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}}))
    msgs.append(("/two", "geometry_msgs/msg/PointStamped", ns + 1, {
        "header": header(ns), "point": {"x": 1, "y": 2, "z": 3}}))
    # a joint the model lacks
    msgs.append(("/unknown_joint", "sensor_msgs/msg/JointState", ns, {
        "header": header(ns), "name": names + ["gripper"], "position": random_q(rng) + [0.5],
        "velocity": [], "effort": []}))
    msgs.sort(key=lambda m: m[2])
    return msgs, [joint_header()] + table.rows


def write_two_types(path, msgs):
    """mcap-ros2-support keeps one channel a topic: a second channel is registered by hand."""
    with open(path, "wb") as f:
        w = McapRos2Writer(f, chunk_size=4096, compression=CompressionType.ZSTD)
        schemas = {}
        for topic, msgtype, ns, msg in msgs:
            if msgtype not in schemas:
                schemas[msgtype] = w.register_msgdef(msgtype, definition(msgtype))
            key = f"{topic} {msgtype}"
            if topic == "/two" and key not in w._channel_ids:
                w._channel_ids[key] = w._writer.register_channel(
                    topic=topic, message_encoding="cdr", schema_id=schemas[msgtype].id)
            if topic == "/two":
                w._writer.add_message(channel_id=w._channel_ids[key], log_time=ns,
                                      publish_time=ns, sequence=0, data=encode(msgtype, msg))
                continue
            w.write_message(topic, schemas[msgtype], msg, log_time=ns, publish_time=ns)
        w.finish()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check-mcap", help="read back an MCAP file `fk` wrote and check it")
    a = ap.parse_args()
    if a.check_mcap:
        return check_mcap(a.check_mcap)

    OUT.mkdir(parents=True, exist_ok=True)
    msgs, expected, vendor = main_messages()
    write_mcap(OUT / "zstd.mcap", msgs, CompressionType.ZSTD)
    write_mcap(OUT / "lz4.mcap", msgs, CompressionType.LZ4)
    write_mcap(OUT / "plain.mcap", msgs, CompressionType.NONE)
    db3 = write_db3(OUT / "db3", msgs)
    humble = OUT / "humble.db3"
    shutil.copy(db3, humble)
    con = sqlite3.connect(humble)
    con.execute("DROP TABLE message_definitions")
    con.commit()
    con.execute("VACUUM")
    con.close()
    for name, rows in expected.items():
        write_csv(name, rows)
    (OUT / "vendor_map.json").write_text(json.dumps(
        {"format": "tarantula-joint-map/1", "joints": vendor}, indent=2) + "\n")

    # the joint topic alone, uncompressed small chunks: cut off, and a CRC mismatch
    joints_only = [m for m in msgs if m[0] == "/joint_states"]
    full = write_mcap(OUT / "cut.mcap", joints_only, CompressionType.NONE, chunk_size=1024)
    from mcap.reader import make_reader
    with open(OUT / "cut.mcap", "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    chunks = sorted(chunks, key=lambda c: c.chunk_start_offset)
    ends = [c.chunk_start_offset + c.chunk_length for c in chunks]
    cut = ends[len(ends) // 2] + 100  # inside the chunk after the middle one
    whole = [c for c, e in zip(chunks, ends) if e <= cut]
    # log times rise through the file: the whole chunks hold the messages up to the last's end
    last = whole[-1].message_end_time
    before = sum(1 for m in joints_only if m[2] <= last)
    (OUT / "cut.mcap").write_bytes(full[:cut])
    # every message before the cut is in a whole chunk or in the one cut: at least `before`
    (OUT / "expected" / "cut.json").write_text(json.dumps(
        {"cut_at_byte": cut, "messages_in_whole_chunks": before}, indent=2) + "\n")

    crc = bytearray(full)
    first = encode("sensor_msgs/msg/JointState", joints_only[0][3])
    at = bytes(crc).find(first)
    assert at > 0
    crc[at + len(first) - 20] ^= 0x01  # a bit of a velocity value: the structure stays
    (OUT / "crc.mcap").write_bytes(bytes(crc))

    faults, fault_rows = fault_messages()
    write_two_types(OUT / "faults.mcap", faults)
    write_csv("faults", fault_rows)
    print(f"wrote {OUT}")


def check_mcap(path):
    """Reads an MCAP file that `fk --mcap` wrote with mcap-ros2-support and checks it."""
    from mcap_ros2.reader import read_ros2_messages
    counts = {}
    first_tf = None
    description = None
    for m in read_ros2_messages(path):
        counts[m.channel.topic] = counts.get(m.channel.topic, 0) + 1
        if m.channel.topic == "/robot_description" and description is None:
            description = m.ros_msg.data
        if m.channel.topic == "/tf" and first_tf is None:
            first_tf = m.ros_msg
    if description is None or "<robot" not in description:
        sys.exit(f"{path}: no URDF on /robot_description")
    if not counts.get("/tf"):
        sys.exit(f"{path}: no /tf messages")
    frames = [(t.header.frame_id, t.child_frame_id) for t in first_tf.transforms]
    print(f"{path}: /robot_description 1 URDF ({len(description)} bytes), /tf {counts['/tf']} "
          f"messages of {len(frames)} transforms, first {frames[0][0]} -> {frames[0][1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main() or 0)
