#!/usr/bin/env python3
"""The peer of `tarantula log export` in scripts/bench.sh: the same JointState export with the
pure-Python `rosbags` library, and the writer of the benchmark's bags.

    log_bench.py write DIR N      # DIR/joints.mcap and DIR/joints-db3/ (rosbags' writer):
                                  # N JointState messages of 16 joints (the Tarantula's, by
                                  # their URDF names, in a fixed order)
    log_bench.py export BAG OUT   # BAG's /joint_states -> OUT, the table `log export` writes
                                  # (t_s, then every joint in deg or m)
"""

import math
import struct
import sys
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

LEGS = ["leg1", "leg2", "leg3", "leg4"]
JOINTS = ["theta1", "b2", "theta3", "theta4"]
NAMES = [f"{l}.{j}" for l in LEGS for j in JOINTS]
URDF = [n.replace(".", "_") for n in NAMES]
REVOLUTE = [not n.endswith("b2") for n in NAMES]
T0 = 1_700_000_000 * 10**9
typestore = get_typestore(Stores.ROS2_HUMBLE)


def cdr_template():
    """One JointState serialised by rosbags, and where its stamp and positions lie in it."""
    import numpy as np
    JointState = typestore.types["sensor_msgs/msg/JointState"]
    Header = typestore.types["std_msgs/msg/Header"]
    Time = typestore.types["builtin_interfaces/msg/Time"]
    m = JointState(header=Header(stamp=Time(sec=0, nanosec=0), frame_id=""), name=URDF,
                   position=np.zeros(16), velocity=np.zeros(0), effort=np.zeros(0))
    data = bytes(typestore.serialize_cdr(m, "sensor_msgs/msg/JointState"))
    # the stamp follows the 4-byte header; the positions end before the two empty counts
    end = len(data) - 8
    return data[:4], data[12:end - 128], data[end:]


def write(folder, n):
    folder = Path(folder)
    head, middle, tail = cdr_template()
    pos = struct.Struct("<16d")
    for plugin, path in [(StoragePlugin.MCAP, folder / "joints-mcap"),
                         (StoragePlugin.SQLITE3, folder / "joints-db3")]:
        with Writer(path, version=9, storage_plugin=plugin) as w:
            c = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=typestore)
            for k in range(n):
                t = T0 + k * 1_000_000
                q = [0.1 + 1e-6 * k + 0.01 * j for j in range(16)]
                data = head + struct.pack("<iI", t // 10**9, t % 10**9) + middle + pos.pack(*q) + tail
                w.write(c, t, data)


def seconds(ns):
    s, f = divmod(ns, 10**9)
    return str(s) if f == 0 else f"{s}.{f:09d}".rstrip("0")


def number(x):
    """A number as the toolkit writes it: the shortest round trip, no `.0` on a whole one."""
    r = repr(x)
    return r[:-2] if r.endswith(".0") else r


def export(bag, out):
    index = {u: i for i, u in enumerate(URDF)}
    # SI -> deg as the toolkit divides, so that both write the same digits
    scale = [math.pi / 180 if r else 1.0 for r in REVOLUTE]
    q = [0.0] * 16
    with AnyReader([Path(bag)], default_typestore=typestore) as reader, open(out, "w") as f:
        f.write("t_s," + ",".join(n + ("_deg" if r else "_m") for n, r in zip(NAMES, REVOLUTE)) + "\n")
        conns = [c for c in reader.connections if c.topic == "/joint_states"]
        for conn, _, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            for name, p in zip(m.name, m.position):
                q[index[name]] = p
            t = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
            f.write(seconds(t) + "," + ",".join(number(float(v) / s) for v, s in zip(q, scale)) + "\n")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "write":
        write(sys.argv[2], int(sys.argv[3]))
    elif len(sys.argv) == 4 and sys.argv[1] == "export":
        export(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
