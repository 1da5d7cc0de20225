#!/usr/bin/env python3
"""Robotics Toolbox's C++ ik_LM against `tarantula ik --solver numeric`, per core, on the same
full-pose targets: a UR5 (tests/data/ik/ur5.urdf, read by RTB's URDF reader) and leg1 of a
tarantula model (RTB's DHRobot, as scripts/ik_rtb_compare.py builds it).

For each chain: joint values drawn uniformly within the limits (seeded), their tool poses as
targets; ik_LM (joint limits on, its defaults: 30 iterations a search, up to 100 searches,
tolerance 1e-6) from each joint's 0 moved into its limits; then the same poses as a CSV through
`tarantula ik --solver numeric`, the whole command timed (reading, solving, writing). Both on
one core: this process is pinned to core 0 (where the system allows it), and the command it
starts with it. The command starts each row from the answer
of the row before, which for unrelated targets is as far off as any other start. Prints the
time per solve of each, wall and CPU (the process's own for ik_LM, the command's user and
system time for tarantula: on a shared machine the wall time of a short command is mostly
waiting for the core), the successes (RTB) and statuses (tarantula), and the ratios.

usage: scripts/ik_rtb_speed.py [TARANTULA] [SOLVES]
"""
import csv
import io
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
import roboticstoolbox as rtb

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ik_rtb_compare import leg_robot  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def targets(robot, solves, seed):
    lo, hi = robot.qlim
    rng = np.random.default_rng(seed)
    return [robot.fkine(lo + (hi - lo) * rng.random(robot.n)) for _ in range(solves)]


def time_rtb(robot, poses):
    lo, hi = robot.qlim
    start = np.clip(np.zeros(robot.n), lo, hi)
    robot.ik_LM(poses[0], q0=start, joint_limits=True)  # first-call set-up
    t0, c0 = time.perf_counter(), time.process_time()
    answers = [robot.ik_LM(t, q0=start, joint_limits=True) for t in poses]
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
    per = 1e6 / len(poses)
    return per * elapsed, per * cpu, sum(bool(a.success) for a in answers)


def time_tarantula(exe, model, leg, poses):
    out = io.StringIO()
    w = csv.writer(out)
    w.writerow([f"{leg}.{c}" for c in ("x_m", "y_m", "z_m", "qw", "qx", "qy", "qz")])
    for t in poses:
        q = t.UnitQuaternion().vec  # s, v
        w.writerow([*t.t, *q])
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        f.write(out.getvalue())
        path = f.name
    cmd = [exe, "ik", "-m", model, "--solver", "numeric", "--legs", leg, path]
    subprocess.run(cmd + ["-o", os.devnull], check=True, capture_output=True)  # warm the cache
    def children_cpu():
        r = resource.getrusage(resource.RUSAGE_CHILDREN)
        return r.ru_utime + r.ru_stime

    t0, c0 = time.perf_counter(), children_cpu()
    run = subprocess.run(cmd, check=True, capture_output=True, text=True)
    elapsed, cpu = time.perf_counter() - t0, children_cpu() - c0
    os.unlink(path)
    rows = list(csv.DictReader(io.StringIO(run.stdout)))
    statuses = {}
    for r in rows:
        statuses[r[f"{leg}.status"]] = statuses.get(r[f"{leg}.status"], 0) + 1
    per = 1e6 / len(poses)
    return per * elapsed, per * cpu, statuses


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else "tarantula"
    solves = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
    warnings.simplefilter("ignore")
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})  # both solvers on one core (inherited by the command)
    ur5_path = os.path.join(ROOT, "tests/data/ik/ur5.urdf")
    ur5 = rtb.Robot.URDF(ur5_path)
    model_path = os.path.join(ROOT, "data/tarantula.json")
    with open(model_path) as f:
        leg = leg_robot(json.load(f))
    for name, robot, model, leg_name in (
        ("UR5 (tests/data/ik/ur5.urdf)", ur5, ur5_path, "tool0"),
        ("tarantula leg1 (data/tarantula.json)", leg, model_path, "leg1"),
    ):
        poses = targets(robot, solves, 3)
        rtb_us, rtb_cpu, ok = time_rtb(robot, poses)
        ours_us, ours_cpu, statuses = time_tarantula(exe, model, leg_name, poses)
        print(
            f"{name}: {solves} random full-pose targets, one core (wall time; CPU time)\n"
            f"  roboticstoolbox {rtb.__version__} ik_LM (C++, joint limits): {rtb_us:.1f} us a solve ({rtb_cpu:.1f} CPU), {ok} solved\n"
            f"  tarantula ik --solver numeric: {ours_us:.2f} us a row, the whole command ({ours_cpu:.2f} CPU), statuses {statuses}\n"
            f"  ratio {rtb_us / ours_us:.1f}x wall, {rtb_cpu / ours_cpu:.1f}x CPU"
        )


if __name__ == "__main__":
    main()
