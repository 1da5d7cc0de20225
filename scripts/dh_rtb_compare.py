#!/usr/bin/env python3
"""DH tables of `tarantula model dh` against Robotics Toolbox for Python: per URDF and per
convention (standard, modified), the table and its base and tool transforms (`--model-out`)
built as an RTB DHRobot (RevoluteDH/PrismaticDH or RevoluteMDH/PrismaticMDH), its fkine at
random joint values within the limits compared with RTB's own URDF reader's fkine to the leg's
last link (mimic joints given their values from the followed joint). Needs `tarantula` on
the PATH and roboticstoolbox-python.

usage: scripts/dh_rtb_compare.py [ROWS] [URDF[:TOOL,TOOL...]]...
(default: 1000 rows, the files of tests/data/urdf-published/)
"""
import json
import os
import subprocess
import sys
import tempfile
import warnings
import xml.etree.ElementTree as ET

import numpy as np

warnings.filterwarnings("ignore")
import roboticstoolbox as rtb  # noqa: E402
from spatialmath import SE3, SO3  # noqa: E402

FIXTURES = [
    "tests/data/urdf-published/ur-like-arm-rpy-frames.urdf",
    "tests/data/urdf-published/ur-like-arm-offsets-along-links.urdf",
    "tests/data/urdf-published/redundant-7dof-arm-mimic-fingers.urdf",
    "tests/data/urdf-published/quadruped-hip-offsets-turned-frames.urdf",
    "tests/data/urdf-published/quadruped-rotor-links.urdf:FL_foot,FR_foot,RL_foot,RR_foot",
    "tests/data/urdf-published/wheeled-legged-continuous-wheels.urdf:FL_foot,FR_foot,RL_foot,RR_foot",
]


def transform(doc):
    t = doc.get("translation_m", [0, 0, 0])
    r = np.array(doc.get("rotation", np.eye(3)), dtype=float)
    return SE3.Rt(SO3(r, check=False), t)


def dh_robot(leg):
    modified = leg.get("dh_convention") == "modified"
    links = []
    for j in leg["joints"]:
        assert "beta_deg" not in j, "a Hayati beta has no DHRobot form"
        a, alpha, theta = j["a_m"], np.radians(j["alpha_deg"]), np.radians(j["theta_deg"])
        d = j["d_m"] if modified else j["b_m"]
        if j["kind"] == "revolute":
            cls = rtb.RevoluteMDH if modified else rtb.RevoluteDH
            links.append(cls(d=d, a=a, alpha=alpha, offset=theta))
        else:
            cls = rtb.PrismaticMDH if modified else rtb.PrismaticDH
            links.append(cls(theta=theta, a=a, alpha=alpha, offset=d))
    return rtb.DHRobot(links, base=transform(leg["base"]), tool=transform(leg["tool"]),
                       name=leg["name"])


def urdf_joints(path):
    root = ET.parse(path).getroot()
    joints = {}
    for j in root.findall("joint"):
        limit = j.find("limit")
        kind = j.get("type")
        if kind in ("revolute", "prismatic") and limit is not None:
            lo, hi = float(limit.get("lower")), float(limit.get("upper"))
        else:
            lo, hi = -np.pi, np.pi
        m = j.find("mimic")
        mimic = None if m is None else (m.get("joint"), float(m.get("multiplier", 1)),
                                        float(m.get("offset", 0)))
        joints[j.find("child").get("link")] = dict(name=j.get("name"), kind=kind,
                                                   parent=j.find("parent").get("link"),
                                                   lo=lo, hi=hi, mimic=mimic)
    return joints


def moving_path(joints, tool):
    path, at = [], tool
    while at in joints:
        if joints[at]["kind"] != "fixed":
            path.append(at)
        at = joints[at]["parent"]
    return path[::-1]


def rtb_robot(path, tmp):
    """RTB's robot from the URDF without its visuals and collisions (RTB resolves package://
    meshes, which kinematics does not need)."""
    tree = ET.parse(path)
    for link in tree.getroot().findall("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    bare = os.path.join(tmp, "bare.urdf")
    tree.write(bare)
    return rtb.Robot.URDF(bare)


def compare(spec, rows, seed=1):
    path, _, tools = spec.partition(":")
    joints = urdf_joints(path)
    with tempfile.TemporaryDirectory() as tmp:
        truth = rtb_robot(path, tmp)
    index = {link.name: link.jindex for link in truth.links if link.isjoint}
    by_name = {j["name"]: child for child, j in joints.items()}
    rng = np.random.default_rng(seed)
    worst = {}
    with tempfile.TemporaryDirectory() as tmp:
        for convention in ("standard", "modified"):
            out = f"{tmp}/{convention}.json"
            cmd = ["tarantula", "model", "dh", "--convention", convention, path,
                   "-o", f"{tmp}/table.csv", "--model-out", out]
            if tools:
                cmd += ["--tool-links", tools]
            subprocess.run(cmd, check=True)
            model = json.load(open(out))
            wp, wr = 0.0, 0.0
            for leg in model["legs"]:
                robot = dh_robot(leg)
                chain = moving_path(joints, leg["name"])
                for _ in range(rows):
                    values = {c: rng.uniform(j["lo"], j["hi"]) for c, j in joints.items()
                              if j["kind"] != "fixed"}
                    for c, j in joints.items():
                        if j["mimic"]:
                            target, mult, off = j["mimic"]
                            values[c] = mult * values[by_name[target]] + off
                    full = np.zeros(truth.n)
                    for c, v in values.items():
                        full[index[c]] = v
                    want = truth.fkine(full, end=leg["name"]).A
                    got = robot.fkine([values[c] for c in chain]).A
                    wp = max(wp, np.abs(got[:3, 3] - want[:3, 3]).max())
                    wr = max(wr, np.abs(got[:3, :3] - want[:3, :3]).max())
            worst[convention] = (wp, wr)
            print(f"{path}: {convention} DH, {len(model['legs'])} legs, {rows} rows each: "
                  f"max |position difference| {wp:.2e} m, max |rotation difference| {wr:.2e}")
    return max(max(w) for w in worst.values())


def main():
    args = sys.argv[1:]
    rows = int(args.pop(0)) if args and args[0].isdigit() else 1000
    worst = max(compare(s, rows) for s in (args or FIXTURES))
    print(f"largest difference over all: {worst:.2e}")
    if worst > 1e-9:
        sys.exit("dh_rtb_compare: the DH tables and the URDFs disagree by more than 1e-9")


if __name__ == "__main__":
    main()
