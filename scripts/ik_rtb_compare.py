#!/usr/bin/env python3
"""Robotics Toolbox for Python's ikine_LM on the same chain as `benches/ik.rs`'s numerical case.

Builds leg1 of a tarantula model (standard DH, base and tool transforms, joint limits) as an
RTB DHRobot, draws joint values uniformly within the limits (seeded), takes their tool poses as
targets, and times ikine_LM (joint limits on) from the same start as the Rust bench: each joint's
0 moved into its limits. Prints the time per solve, the successes and the largest position error
of the answers by RTB's own fkine.

usage: scripts/ik_rtb_compare.py [MODEL] [SOLVES]
"""
import json
import sys
import time

import numpy as np
import roboticstoolbox as rtb
from spatialmath import SE3, SO3


def transform(doc):
    t = doc.get("translation_m", [0, 0, 0])
    r = np.array(doc.get("rotation", np.eye(3)), dtype=float)
    return SE3.Rt(SO3(r, check=False), t)


def leg_robot(model, index=0):
    leg = model["legs"][index]
    links = []
    for j in leg["joints"]:
        a, alpha = j["a_m"], np.radians(j["alpha_deg"])
        b, theta = j["b_m"], np.radians(j["theta_deg"])
        if j["kind"] == "revolute":
            lim = [np.radians(j["min_deg"]), np.radians(j["max_deg"])]
            links.append(rtb.RevoluteDH(d=b, a=a, alpha=alpha, offset=theta, qlim=lim))
        else:
            lim = [j["min_m"], j["max_m"]]
            links.append(rtb.PrismaticDH(theta=theta, a=a, alpha=alpha, offset=b, qlim=lim))
    return rtb.DHRobot(links, base=transform(leg["base"]), tool=transform(leg["tool"]), name=leg["name"])


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "data/tarantula.json"
    solves = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    with open(path) as f:
        model = json.load(f)
    robot = leg_robot(model)
    lo, hi = robot.qlim
    rng = np.random.default_rng(3)
    qs = lo + (hi - lo) * rng.random((solves, robot.n))
    targets = [robot.fkine(q) for q in qs]
    start = np.clip(np.zeros(robot.n), lo, hi)
    # warm-up (imports, first-call set-up)
    robot.ikine_LM(targets[0], q0=start, joint_limits=True)
    ok, worst = 0, 0.0
    t0 = time.perf_counter()
    answers = [robot.ikine_LM(t, q0=start, joint_limits=True) for t in targets]
    elapsed = time.perf_counter() - t0
    for t, s in zip(targets, answers):
        if s.success:
            ok += 1
            worst = max(worst, float(np.linalg.norm(robot.fkine(s.q).t - t.t)))
    print(
        f"roboticstoolbox {rtb.__version__} ikine_LM (joint limits), {robot.name} of {path}: "
        f"{1e6 * elapsed / solves:.1f} us a solve over {solves} full-pose targets, "
        f"{ok} solved, largest position error {worst:.2e} m"
    )


if __name__ == "__main__":
    main()
