#!/usr/bin/env python3
"""URDF export against an independent URDF reader: Robotics Toolbox for Python's forward
kinematics of the URDF that `tarantula model urdf` writes, compared with `tarantula fk` on the
original model, at random joint values within the limits (every joint given, mimic ignored by
both). Needs `tarantula` on the PATH and roboticstoolbox-python (`pip install
roboticstoolbox-python`).

Usage: accuracy_urdf.py MODEL... (default: the shipped models and the test robot)
"""

import csv
import io
import re
import subprocess
import sys
import tempfile
import warnings
import xml.etree.ElementTree as ET

import numpy as np

warnings.filterwarnings("ignore")
import roboticstoolbox as rtb  # noqa: E402


def legs_of(urdf_text):
    """Per leg (= wheel link name), its joints in order: (urdf name, joint name, lower, upper, prismatic)."""
    root = ET.fromstring(urdf_text)
    legs = {}
    for j in root.findall("joint"):
        child = j.find("child").get("link")
        m = re.fullmatch(r"(.*)_link(\d+)", child)
        if not m or j.get("type") == "fixed":
            continue
        leg, i = m.group(1), int(m.group(2))
        limit = j.find("limit")
        lo, hi = (-np.pi, np.pi) if limit is None else (float(limit.get("lower")), float(limit.get("upper")))
        name = j.get("name")[len(leg) + 1:]
        legs.setdefault(leg, []).append((i, j.get("name"), name, lo, hi, j.get("type") == "prismatic"))
    return {leg: [r[1:] for r in sorted(rows)] for leg, rows in legs.items()}


def compare(model, rows=200, seed=1):
    with tempfile.TemporaryDirectory() as tmp:
        urdf = f"{tmp}/robot.urdf"
        subprocess.run(["tarantula", "model", "urdf", model, "-o", urdf], check=True)
        text = open(urdf).read()
        legs = legs_of(text)
        robot = rtb.Robot.URDF(urdf)
        index = {link.name: link.jindex for link in robot.links if link.isjoint}
        child_of = {j.get("name"): j.find("child").get("link") for j in ET.fromstring(text).findall("joint")}
        rng = np.random.default_rng(seed)
        worst_p, worst_r = 0.0, 0.0
        for leg, joints in legs.items():
            header = [f"{leg}.{name}_{'m' if pris else 'rad'}" for _, name, _, _, pris in joints]
            q = np.array([[rng.uniform(lo, hi) for _, _, lo, hi, _ in joints] for _ in range(rows)])
            table = io.StringIO()
            w = csv.writer(table)
            w.writerow(header)
            w.writerows([[repr(float(v)) for v in r] for r in q])
            out = subprocess.run(
                ["tarantula", "fk", "--model", model, "--legs", leg, "--limits", "ignore"],
                input=table.getvalue(), capture_output=True, text=True, check=True,
            ).stdout
            poses = list(csv.DictReader(io.StringIO(out)))
            for r, pose in zip(q, poses):
                full = np.zeros(robot.n)
                for (urdf_name, *_), v in zip(joints, r):
                    full[index[child_of[urdf_name]]] = v
                T = robot.fkine(full, end=leg).A
                p = np.array([float(pose[f"{leg}.{k}_m"]) for k in "xyz"])
                w, x, y, z = (float(pose[f"{leg}.{k}"]) for k in ("qw", "qx", "qy", "qz"))
                R = np.array([
                    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
                ])
                worst_p = max(worst_p, np.abs(T[:3, 3] - p).max())
                worst_r = max(worst_r, np.abs(T[:3, :3] - R).max())
        n = sum(len(j) for j in legs.values())
        print(f"{model}: {len(legs)} legs, {n} joints, {rows} random configurations per leg: "
              f"max |position difference| {worst_p:.2e} m, max |rotation difference| {worst_r:.2e}")
        return worst_p, worst_r


if __name__ == "__main__":
    models = sys.argv[1:] or ["data/tarantula.json", "data/tarantula-identified.json", "data/puma560.json",
                              "tests/fixtures/mini.urdf"]
    worst = [compare(m) for m in models]
    if max(max(w) for w in worst) > 1e-9:
        sys.exit("accuracy_urdf: Robotics Toolbox and tarantula disagree by more than 1e-9")
