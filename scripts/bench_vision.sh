#!/usr/bin/env bash
# Tracking speed on 1280 x 1024 frames with 6 markers in view (MJPG video, decoding included):
# the criterion benchmark, `tarantula track poses` timed as a command, and the plain
# OpenCV-Python loop on the same video when Python's opencv package is importable.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
cargo bench --bench vision -- --noplot
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
t=target/release/tarantula
$t track markers --ids 0-5 --cols 3 --gap-mm 400 -o "$work/wall.svg" --map "$work/wall.json"
$t track render -c data/paper_camera.yml -m "$work/wall.json" -p data/synthetic/path.csv \
  -o "$work/walk.avi" --fourcc MJPG -q
frames=$(($(wc -l < data/synthetic/path.csv) - 1))
for windows in 3,23,10 15,15,10; do
  start=$(date +%s.%N)
  $t track poses "$work/walk.avi" -c data/paper_camera.yml -m "$work/wall.json" -q \
    --threshold-px "$windows" -o "$work/poses.csv"
  end=$(date +%s.%N)
  echo "tarantula track poses (threshold windows $windows): $frames frames in" \
    "$(echo "$end - $start" | bc) s, $(echo "$frames / ($end - $start)" | bc) frames/s"
done
if /usr/bin/python3 -c "import cv2" 2>/dev/null; then
  /usr/bin/python3 scripts/vision_opencv_loop.py "$work/walk.avi" "$work/wall.json" data/paper_camera.yml
else
  echo "python3 opencv not importable: no OpenCV-Python comparison"
fi
