#!/usr/bin/env python3
"""Random, independent camera views of a planar marker map, for a photo set that has nothing
to predict from frame to frame (calibration captures, the views of a map, a camera that
jumps):

    python3 scripts/vision_random_views.py CAMERA.yml MAP.json N OUT.csv \
        [--near-m 4] [--far-m 5] [--tilt-deg 20] [--seed 1]

Each view looks at a point near the map's centre (within 0.1 m) from a distance drawn
uniformly between --near-m and --far-m, along a direction drawn uniformly within --tilt-deg
of the map plane's normal, the camera turned about its axis by an angle drawn uniformly over
the full turn; a view is drawn again until every marker's card (one cell around it) projects
at least 4 px inside the image (pinhole, the camera matrix alone). Writes frame, t_s, x_m,
y_m, z_m, qw, qx, qy, qz (camera -> map, camera x right, y down, z forward), as
`track render --poses` reads them. Standard library only."""
import argparse
import json
import math
import random
import re


def camera_matrix(path):
    text = open(path).read()
    data = re.search(r"camera_matrix:.*?data:\s*\[([^\]]*)\]", text, re.S).group(1)
    k = [float(v) for v in data.replace("\n", " ").split(",")]
    w = int(re.search(r"image_width:\s*(\d+)", text).group(1))
    h = int(re.search(r"image_height:\s*(\d+)", text).group(1))
    return k[0], k[4], k[2], k[5], w, h


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unit(a):
    n = math.sqrt(dot(a, a))
    return [v / n for v in a]


def quaternion(r):
    """(w, x, y, z) of a rotation matrix given by its columns r[0], r[1], r[2]."""
    m = [[r[c][row] for c in range(3)] for row in range(3)]
    t = m[0][0] + m[1][1] + m[2][2]
    if t > 0:
        s = 2 * math.sqrt(1 + t)
        return s / 4, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s
    i = max(range(3), key=lambda k: m[k][k])
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * math.sqrt(1 + m[i][i] - m[j][j] - m[k][k])
    q = [0.0, 0.0, 0.0]
    q[i] = s / 4
    q[j] = (m[j][i] + m[i][j]) / s
    q[k] = (m[k][i] + m[i][k]) / s
    return (m[k][j] - m[j][k]) / s, q[0], q[1], q[2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("camera")
    ap.add_argument("map")
    ap.add_argument("n", type=int)
    ap.add_argument("out")
    ap.add_argument("--near-m", type=float, default=4.0)
    ap.add_argument("--far-m", type=float, default=5.0)
    ap.add_argument("--tilt-deg", type=float, default=20.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    fx, fy, cx, cy, width, height = camera_matrix(a.camera)
    markers = [m["corners_m"] for m in json.load(open(a.map))["markers"]]
    points = [c for m in markers for c in m]
    centre = [sum(p[i] for p in points) / len(points) for i in range(3)]
    # the plane's normal, towards the side the markers face (corners counter-clockwise seen from it)
    m0 = markers[0]
    normal = unit(cross(sub(m0[1], m0[0]), sub(m0[3], m0[0])))
    normal = [-v for v in normal]
    # each marker's card: its corners pushed one cell (of 8) out from its centre
    cards = []
    for m in markers:
        c = [sum(p[i] for p in m) / 4 for i in range(3)]
        cards.extend([[c[i] + (p[i] - c[i]) * 10 / 8 for i in range(3)] for p in m])
    e1 = unit(sub(m0[1], m0[0]))
    e2 = cross(normal, e1)
    rng = random.Random(a.seed)
    with open(a.out, "w") as out:
        out.write("frame,t_s,x_m,y_m,z_m,qw,qx,qy,qz\n")
        frame = 0
        while frame < a.n:
            tilt = math.acos(1 - rng.random() * (1 - math.cos(math.radians(a.tilt_deg))))
            turn = rng.uniform(0, 2 * math.pi)
            d = [math.cos(tilt) * normal[i]
                 + math.sin(tilt) * (math.cos(turn) * e1[i] + math.sin(turn) * e2[i]) for i in range(3)]
            target = [centre[i] + rng.uniform(-0.1, 0.1) * e1[i] + rng.uniform(-0.1, 0.1) * e2[i]
                      for i in range(3)]
            eye = [target[i] + rng.uniform(a.near_m, a.far_m) * d[i] for i in range(3)]
            z = unit(sub(target, eye))
            roll = rng.uniform(0, 2 * math.pi)
            up = [math.cos(roll) * e1[i] + math.sin(roll) * e2[i] for i in range(3)]
            x = unit(cross(up, z))
            y = cross(z, x)
            inside = True
            for p in cards:
                v = sub(p, eye)
                zc = dot(v, z)
                u, w = fx * dot(v, x) / zc + cx, fy * dot(v, y) / zc + cy
                if not (4 <= u <= width - 5 and 4 <= w <= height - 5):
                    inside = False
                    break
            if not inside:
                continue
            qw, qx, qy, qz = quaternion([x, y, z])
            out.write(f"{frame},{frame / 40:.4f},{eye[0]:.6f},{eye[1]:.6f},{eye[2]:.6f},"
                      f"{qw:.8f},{qx:.8f},{qy:.8f},{qz:.8f}\n")
            frame += 1


if __name__ == "__main__":
    main()
