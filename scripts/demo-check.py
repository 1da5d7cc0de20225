#!/usr/bin/env python3
"""The demo as a test: runs scripts/demo.sh (its output passes through) and checks what it
made against the README's promises.

    scripts/demo-check.py [--log FILE]     (--log: check a saved run instead of running it)

Checks, each failure one line:
* every file the demo lists under "Files in out/:" exists, and so do its two frame folders;
* every output the README's demo table names (`name`, `prefix-*.csv`, `folder/`) is in out/
  and not empty;
* the summary figures are within their bounds (BOUNDS below; the README states them): the
  trunk through the paper's J1..J4 is 0.28608 x 0.16946 m, the trajectory test's turn is
  90 deg and its segments 4 m and 1 m, and the marker map holds every marker of
  data/map/three-boards.json at a small reprojection RMS.

Exit status 0 when all hold, 1 otherwise. Python 3 standard library only.
"""

import argparse
import glob
import json
import os
import re
import subprocess
import sys

# The figures and how far they may be from what they should be. The trunk is a closed-form
# fit of the paper's four printed points, so only its 5 printed decimals count. The rendered
# trajectory test is tracked to 0.6 mm (4 m leg, 80 samples) and 0.07 mm (1 m leg, 21 samples)
# RMS from the fitted lines, which makes the turn's standard deviation about 0.005 deg: 0.1 deg
# leaves room for tracking several times worse and still catches a broken chain (the paper's
# real robot gave 87.8 deg). Rendered views of the three boards map at 0.13-0.17 px (README,
# track map accuracy).
BOUNDS = {
    "trunk_m": ((0.28608, 0.16946), 0.5e-5),
    "turn_deg": (90.0, 0.1),
    "segments_m": ((4.0, 1.0), 0.002),
    "map_rms_px": 0.3,
}


def run_demo(repo):
    """Runs the demo, echoing its output; returns its lines or exits with its status."""
    p = subprocess.Popen([os.path.join(repo, "scripts", "demo.sh")], cwd=repo,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    for line in p.stdout:
        sys.stdout.write(line)
        sys.stdout.flush()
        lines.append(line.rstrip("\n"))
    if p.wait() != 0:
        sys.exit(f"demo-check: scripts/demo.sh failed with status {p.returncode}")
    return lines


def readme_outputs(readme):
    """The names in the first column of the README's demo table."""
    with open(readme, encoding="utf-8") as f:
        lines = f.read().splitlines()
    start = next((i for i, x in enumerate(lines) if "`scripts/demo.sh` regenerates" in x), None)
    if start is None:
        return None
    names, in_table = [], False
    for x in lines[start:]:
        if x.startswith("|"):
            in_table = True
            first = x.split("|")[1]
            if first.strip() in ("output",) or set(first.strip()) <= set("-: "):
                continue
            names += re.findall(r"`([^`]+)`", first)
        elif in_table:
            break
    return names


def check(repo, lines):
    failures, figures = [], []
    out = os.path.join(repo, "out")

    # the files the demo lists
    listed = []
    if "Files in out/:" in lines:
        for x in lines[lines.index("Files in out/:") + 1:]:
            x = x.strip()
            folders = re.findall(r"(out/[^ ,]+/)", x)
            if folders:
                for d in folders:
                    if not os.path.isdir(os.path.join(repo, d)) or not os.listdir(os.path.join(repo, d)):
                        failures.append(f"the demo lists {d}, which is missing or empty")
                continue
            listed.append(x)
            if not os.path.isfile(os.path.join(repo, x)):
                failures.append(f"the demo lists {x}, which does not exist")
    else:
        failures.append("the demo printed no 'Files in out/:' list")

    # the outputs the README promises
    names = readme_outputs(os.path.join(repo, "README.md"))
    if not names:
        failures.append("README.md: no demo output table found (after '`scripts/demo.sh` regenerates')")
    for name in names or []:
        path = os.path.join(out, name)
        if name.endswith("/"):
            ok = os.path.isdir(path) and os.listdir(path)
        else:
            ok = any(os.path.getsize(p) > 0 for p in glob.glob(path) if os.path.isfile(p))
        if not ok:
            failures.append(f"README.md's demo table promises out/{name}: not made (or empty)")

    text = "\n".join(lines)

    def number_pair(pattern, what):
        m = re.search(pattern, text)
        if not m:
            failures.append(f"the summary has no {what} line (pattern {pattern!r})")
        return m

    # trunk
    m = number_pair(r"trunk from the paper's J1..J4: ([0-9.]+) x ([0-9.]+) m", "trunk")
    if m:
        (want_l, want_b), tol = BOUNDS["trunk_m"]
        l, b = float(m.group(1)), float(m.group(2))
        figures.append(f"trunk {l} x {b} m")
        if abs(l - want_l) > tol or abs(b - want_b) > tol:
            failures.append(f"trunk {l} x {b} m, expected {want_l} x {want_b} m within {tol} m")

    # turn, from the summary; segment lengths, from the report the demo wrote
    m = number_pair(r"trajectory test: measured turn ([-0-9.]+) deg", "trajectory-test turn")
    if m:
        want, tol = BOUNDS["turn_deg"]
        turn = float(m.group(1))
        figures.append(f"turn {turn} deg")
        if abs(turn - want) > tol:
            failures.append(f"trajectory test turn {turn} deg, expected {want} +- {tol} deg")
    report = os.path.join(out, "trajectory-test-path.json")
    try:
        with open(report) as f:
            lengths = [s["length_m"] for s in json.load(f)["segments"]]
        want, tol = BOUNDS["segments_m"]
        figures.append("segments " + " and ".join(f"{x:.4f}" for x in lengths) + " m")
        if len(lengths) != len(want) or any(abs(x - w) > tol for x, w in zip(lengths, want)):
            failures.append(f"{report}: segments {lengths} m, expected {list(want)} m within {tol} m")
    except (OSError, ValueError, KeyError, TypeError) as e:
        failures.append(f"{report}: no segment lengths ({e})")

    # marker map
    m = number_pair(r"marker map: (\d+) markers, ([0-9.]+) px RMS", "marker map")
    if m:
        with open(os.path.join(repo, "data", "map", "three-boards.json")) as f:
            truth = len(json.load(f)["markers"])
        n, rms = int(m.group(1)), float(m.group(2))
        figures.append(f"map {n} markers at {rms} px")
        if n != truth:
            failures.append(f"marker map has {n} markers, data/map/three-boards.json has {truth}")
        if rms > BOUNDS["map_rms_px"]:
            failures.append(f"marker map RMS {rms} px, expected at most {BOUNDS['map_rms_px']} px")
    return failures, figures, len(listed)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--log", help="a saved output of scripts/demo.sh to check instead of running it")
    args = ap.parse_args()
    repo = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
    if args.log:
        with open(args.log, encoding="utf-8") as f:
            lines = f.read().splitlines()
    else:
        lines = run_demo(repo)
    failures, figures, files = check(repo, lines)
    for f in failures:
        print(f"demo-check: FAIL {f}", file=sys.stderr)
    if failures:
        return 1
    print(f"demo-check: ok: {files} files, " + ", ".join(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
