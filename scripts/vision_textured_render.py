#!/usr/bin/env python3
"""An image formation independent of `track render`, for measuring `track poses` on marker
cards standing on a textured surface (a wall, a floor, a workshop) rather than a uniform one.

    python3 scripts/vision_textured_render.py CAMERA.yml MAP.json POSES.csv OUT_FOLDER \
        [--texture 25] [--blur-px 0.8] [--motion-px 0] [--motion-deg 0] [--noise 2] \
        [--every 8] [--seed 1]

Assumptions that differ from `track render`'s: the surface behind the cards carries a
Gaussian texture (standard deviation --texture grey levels about 110, correlated over 4 mm on
the plane, so that it is a property of the surface and moves with it); every pixel is
area-sampled on a 4 x 4 grid of points (the surface over 4 px from any card, where the
texture is smooth and no edge fit reaches, by the pixel's centre), each traced through the exact inverse of the lens
distortion (OpenCV's undistortPoints iterated to 1e-12) onto the markers' plane, and every
pixel an edge crosses or lies next to again with 16 x 16 samples jittered at random
within their cells (area to 1/256 of a pixel, unbiased for edges along the pixel grid); the blur is
OpenCV's GaussianBlur of the area-sampled image, the noise Gaussian, rounding to 8 bits.
Motion blur is the exposure integrated over the camera's motion, not a kernel applied to the
finished image: the camera turns at a steady rate during the exposure, about an axis through
its centre across the optical axis, so far that the image centre moves --motion-px at
--motion-deg (from the image's x axis towards y); the frame is the mean of the area-sampled
images at the midpoints of equal parts of the exposure, at most 1.25 blur sigmas apart
(and 1 px; 0.25 px without blur): the Gaussian blur that follows leaves of the ripple such a
comb has against a steady sweep exp(-2 pi^2 / 1.25^2) = 3e-6 of the contrast. Away from the centre, and through the distortion, the streak is what that
rotation gives, not the same line everywhere; the truth is the pose at mid-exposure.
Markers are read from the dictionary file (`data/aruco_mip_36h12.yml`: 1 = white), on white
cards one cell wide; all markers of the map must lie in one plane. Writes frame_NNNNNN.png
and truth.csv (frame, t_s, x_m, y_m, z_m, qw, qx, qy, qz: camera -> map) as `track render`
does, for `track poses OUT_FOLDER --fps 40 --truth OUT_FOLDER/truth.csv`.
Needs numpy and OpenCV (opencv-contrib-python-headless)."""
import argparse
import csv
import json
import os

import cv2
import numpy as np

WHITE, BACKGROUND, BLACK = 220.0, 110.0, 20.0


def read_camera(path):
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    k = fs.getNode("camera_matrix").mat()
    d = fs.getNode("distortion_coefficients").mat().reshape(-1)
    w = int(fs.getNode("image_width").real())
    h = int(fs.getNode("image_height").real())
    return k, d, w, h


def read_codes(path):
    codes = {}
    for line in open(path):
        if line.startswith("marker_"):
            key, value = line.split(":")
            codes[int(key[7:])] = value.strip().strip('"')
    return codes


def quaternion_matrix(w, x, y, z):
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def shade(rays, r, t, origin, normal, ex, ey, lo, step, grid, corners, codes, bits):
    """The grey level where each ray (camera frame) meets the markers' plane, and the kind of
    surface there (0 the textured surface, then per marker: its card, black and white cells)."""
    cells = bits + 2
    world = rays @ r.T
    depth = ((origin - t) @ normal) / (world @ normal)
    hit = t + world * depth[:, None]
    rel = hit - origin
    u, v = rel @ ex, rel @ ey
    gx, gy = (u - lo[0]) / step, (v - lo[1]) / step
    ix, iy = np.floor(gx).astype(int), np.floor(gy).astype(int)
    fx, fy = gx - ix, gy - iy
    ok = (ix >= 0) & (iy >= 0) & (ix < grid.shape[1] - 1) & (iy < grid.shape[0] - 1)
    ix, iy = np.clip(ix, 0, grid.shape[1] - 2), np.clip(iy, 0, grid.shape[0] - 2)
    tex = (
        grid[iy, ix] * (1 - fx) * (1 - fy)
        + grid[iy, ix + 1] * fx * (1 - fy)
        + grid[iy + 1, ix] * (1 - fx) * fy
        + grid[iy + 1, ix + 1] * fx * fy
    )
    level = BACKGROUND + np.where(ok, tex, 0.0)
    kind = np.zeros(len(hit), np.int32)
    for j, (mid, c) in enumerate(corners.items()):
        side = np.linalg.norm(c[1] - c[0])
        mx = (c[1] - c[0]) / side
        my = (c[3] - c[0]) / side
        # only the rays near the card (its box on the plane, a cell wider) are traced further
        card_uv = (c - origin) @ np.stack([ex, ey], 1)
        margin = 2.0 * side / cells
        near = np.nonzero(
            (u >= card_uv[:, 0].min() - margin)
            & (u <= card_uv[:, 0].max() + margin)
            & (v >= card_uv[:, 1].min() - margin)
            & (v <= card_uv[:, 1].max() + margin)
        )[0]
        a_ = (hit[near] - c[0]) @ mx / side * cells
        b_ = (hit[near] - c[0]) @ my / side * cells
        card = (a_ >= -1) & (a_ < cells + 1) & (b_ >= -1) & (b_ < cells + 1)
        level[near[card]] = WHITE
        kind[near[card]] = 3 * j + 1
        inside = (a_ >= 0) & (a_ < cells) & (b_ >= 0) & (b_ < cells)
        col, lin = np.floor(a_[inside]).astype(int), np.floor(b_[inside]).astype(int)
        code = np.array([ch == "1" for ch in codes[mid]]).reshape(bits, bits)
        white = np.zeros((cells, cells), bool)
        white[1:-1, 1:-1] = code
        on = white[lin, col]
        level[near[inside]] = np.where(on, WHITE, BLACK)
        kind[near[inside]] = 3 * j + 2 + on
    level[depth <= 0] = BACKGROUND
    kind[depth <= 0] = 0
    return level, kind


def main():
    a = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    a.add_argument("camera")
    a.add_argument("map")
    a.add_argument("poses")
    a.add_argument("out")
    a.add_argument("--texture", type=float, default=25.0)
    a.add_argument("--blur-px", type=float, default=0.8)
    a.add_argument("--motion-px", type=float, default=0.0)
    a.add_argument("--motion-deg", type=float, default=0.0)
    a.add_argument("--noise", type=float, default=2.0)
    a.add_argument("--every", type=int, default=8)
    a.add_argument("--seed", type=int, default=1)
    a.add_argument(
        "--dictionary",
        default=os.path.join(os.path.dirname(__file__), "..", "data", "aruco_mip_36h12.yml"),
    )
    args = a.parse_args()
    k, d, w, h = read_camera(args.camera)
    doc = json.load(open(args.map))
    codes = read_codes(args.dictionary)
    bits = 6
    cells = bits + 2
    corners = {m["id"]: np.array(m["corners_m"], float) for m in doc["markers"]}
    # the markers' plane: origin and axes from the first marker
    first = next(iter(corners.values()))
    origin = first[0]
    ex = first[1] - first[0]
    ex /= np.linalg.norm(ex)
    normal = np.cross(first[1] - first[0], first[3] - first[0])
    normal /= np.linalg.norm(normal)
    ey = np.cross(normal, ex)
    for c in corners.values():
        assert np.all(np.abs((c - origin) @ normal) < 1e-9), "markers not in one plane"
    rng = np.random.default_rng(args.seed)
    # surface texture: a 4 mm grid of Gaussian levels over the plane, bilinear between
    step = 0.004
    plane = [(c - origin) @ np.stack([ex, ey], 1) for c in corners.values()]
    lo = np.min([p.min(0) for p in plane], 0) - 3.0
    hi = np.max([p.max(0) for p in plane], 0) + 3.0
    grid = rng.normal(0.0, 1.0, (int((hi[1] - lo[1]) / step) + 2, int((hi[0] - lo[0]) / step) + 2))
    grid = cv2.GaussianBlur(grid, (0, 0), 1.0)
    grid *= args.texture / grid.std()
    # one point in every pixel's centre and 4 x 4 in every pixel, through the exact inverse
    # distortion
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-12)

    def traced(x, y):
        pts = np.stack([x.reshape(-1), y.reshape(-1)], 1).reshape(-1, 1, 2)
        xy = cv2.undistortPoints(pts, k, d, None, None, None, crit).reshape(-1, 2)
        return np.concatenate([xy, np.ones((len(xy), 1))], 1)

    s = 4
    offsets = (np.arange(s) + 0.5) / s - 0.5
    px, py = np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float))
    centres = traced(px, py)
    sx = (px[:, :, None, None] + offsets[None, None, None, :]).repeat(s, 2)
    sy = (py[:, :, None, None] + offsets[None, None, :, None]).repeat(s, 3)
    rays = traced(sx, sy).reshape(h * w, s * s, 3)
    os.makedirs(args.out, exist_ok=True)
    rows = list(csv.DictReader(open(args.poses)))
    truth = open(os.path.join(args.out, "truth.csv"), "w")
    truth.write("frame,t_s,x_m,y_m,z_m,qw,qx,qy,qz\n")
    fine = 16
    # the camera's turn during the exposure: the points' rotation in the camera frame at each
    # sub-position, about the axis across the optical axis that moves the image centre along
    # the motion's direction, by angles evenly spread over the sweep
    spacing = min(1.0, max(0.25, 1.25 * args.blur_px))
    parts = max(1, int(np.ceil(args.motion_px / spacing)))
    focal = 0.5 * (k[0, 0] + k[1, 1])
    sweep_rad = 2.0 * np.arctan(0.5 * args.motion_px / focal)
    a_rad = np.radians(args.motion_deg)
    axis = np.array([-np.sin(a_rad), np.cos(a_rad), 0.0])
    sweep = [
        cv2.Rodrigues(axis * sweep_rad * ((j + 0.5) / parts - 0.5))[0] for j in range(parts)
    ]

    def area_sampled(r, t):
        """The area-sampled image (flat) of the camera at rotation r, position t."""
        # the textured surface far from the cards (over 4 px) by the pixel's centre: the
        # texture is smooth there and no edge fit reaches it; the rest by 4 x 4 points
        centre, centre_kind = shade(
            centres, r, t, origin, normal, ex, ey, lo, step, grid, corners, codes, bits
        )
        reach = np.ones((9, 9), np.uint8)
        near_card = cv2.dilate((centre_kind != 0).reshape(h, w).astype(np.uint8), reach)
        region = np.nonzero(near_card.reshape(-1))[0]
        level, kind = shade(
            rays[region].reshape(-1, 3), r, t, origin, normal, ex, ey, lo, step, grid,
            corners, codes, bits,
        )
        level = level.reshape(len(region), s * s)
        kind = kind.reshape(len(region), s * s)
        kind_max, kind_min = centre_kind.astype(np.float32), centre_kind.astype(np.float32)
        kind_max[region] = kind.max(1)
        kind_min[region] = kind.min(1)
        # pixels that an edge crosses, or may cross between their samples: those where the
        # kinds of surface among the samples of the pixel and of its eight neighbours differ
        # (an edge within an eighth of a pixel of a pixel's border can pass between all its
        # samples, all along a side that lies along the pixel grid), again with 16 x 16
        # samples, each jittered at random within its sixteenth of the pixel: area sampling
        # to 1/256 of a pixel where it matters, with no quantisation an edge along the pixel
        # grid would keep
        square = np.ones((3, 3), np.uint8)
        kmax = cv2.dilate(kind_max.reshape(h, w), square)
        kmin = cv2.erode(kind_min.reshape(h, w), square)
        near = (kmax != kmin).reshape(-1)
        edge = np.nonzero(near)[0]
        ex_, ey_ = (edge % w).astype(float), (edge // w).astype(float)
        base = (np.arange(fine) / fine - 0.5)
        jx = rng.random((len(edge), fine, fine)) / fine
        jy = rng.random((len(edge), fine, fine)) / fine
        fx_ = ex_[:, None, None] + base[None, None, :] + jx
        fy_ = ey_[:, None, None] + base[None, :, None] + jy
        frays = traced(fx_, fy_)
        flevel, _ = shade(frays, r, t, origin, normal, ex, ey, lo, step, grid, corners, codes, bits)
        image = centre
        image[region] = level.mean(1)
        image[edge] = flevel.reshape(len(edge), fine * fine).mean(1)
        return image

    for n, row in enumerate(rows[:: args.every]):
        r = quaternion_matrix(*(float(row[q]) for q in ("qw", "qx", "qy", "qz")))
        t = np.array([float(row[c]) for c in ("x_m", "y_m", "z_m")])
        image = np.mean([area_sampled(r @ q.T, t) for q in sweep], 0).reshape(h, w)
        if args.blur_px > 0:
            image = cv2.GaussianBlur(image, (0, 0), args.blur_px)
        image += rng.normal(0.0, args.noise, image.shape)
        cv2.imwrite(
            os.path.join(args.out, f"frame_{n:06d}.png"),
            np.clip(np.round(image), 0, 255).astype(np.uint8),
        )
        q = [row[c] for c in ("x_m", "y_m", "z_m", "qw", "qx", "qy", "qz")]
        truth.write(f"{n},{n / 40},{','.join(q)}\n")
    truth.close()


if __name__ == "__main__":
    main()
