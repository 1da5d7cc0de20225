#!/usr/bin/env bash
# Benchmarks: the library's criterion benchmarks, then whole commands on large generated inputs.
# Prints one line per figure. `scripts/bench.sh --quick` skips the criterion part,
# `--tracking` runs the tracking comparison alone.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
bin=target/release/tarantula
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "machine: $(nproc) cores, $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"

if [ "${1:-}" != "--quick" ] && [ "${1:-}" != "--tracking" ]; then
  for b in benches/*.rs vision/benches/*.rs; do
    name=$(basename "$b" .rs)
    echo "== criterion: $name"
    # each benchmark's name, time and throughput; not the comparison with the previous run
    cargo bench --quiet --bench "$name" -- --noplot --warm-up-time 1 --measurement-time 3 2>/dev/null \
      | awk '/^[^ ]/ && !/^Found/ { skip = 0; name = $0; sub(/ +time:.*/, "", name); print name
                                     if ($0 ~ /time:/) { sub(/^.* time:/, "  time:"); print }; next }
             /change:/ { skip = 1 } !skip && /(time|thrpt):/ { sub(/^ +/, "  "); print }' || true
  done
fi

# best of 3 wall-clock seconds of a command
best() {
  local label=$1; shift
  local best=0 s t
  for _ in 1 2 3; do
    s=$(date +%s%N); "$@" >/dev/null; t=$(( $(date +%s%N) - s ))
    if [ "$best" -eq 0 ] || [ "$t" -lt "$best" ]; then best=$t; fi
  done
  awk -v l="$label" -v ns="$best" 'BEGIN { printf "%-58s %6.3f s\n", l, ns / 1e9 }'
}

if [ "${1:-}" != "--tracking" ]; then
echo "== commands (best of 3)"
"$bin" quintic -j leg1.theta1_deg=0:90 -j leg1.b2_m=0:0.48 -j leg1.theta3_deg=0:-90 -j leg1.theta4_deg=0:360 \
  --duration-s 10 --rate-hz 99999.99 -o "$work/q.csv"
cut -d, -f1,2,5,8,11 "$work/q.csv" > "$work/joints-1m.csv"
best "fk: 1,000,000-row joint CSV -> pose CSV (file)" "$bin" fk -m data/tarantula.json --legs leg1 "$work/joints-1m.csv" -o "$work/poses.csv"
best "ik: the same 1,000,000 rows, pose CSV -> joint CSV (file)" "$bin" ik -m data/tarantula.json --legs leg1 "$work/poses.csv" -o "$work/ik.csv"
best "ik --position-only: the same rows" "$bin" ik -m data/tarantula.json --legs leg1 --position-only "$work/poses.csv" -o "$work/ik2.csv"
best "workspace: 10,000,000 constrained samples, summary" "$bin" workspace -m data/tarantula.json --constrained --samples 10000000 --summary "$work/s.json" --summary-only
best "workspace: 1,000,000 samples x 4 legs -> point CSV (file)" "$bin" workspace -m data/tarantula.json --constrained --samples 1000000 -o "$work/ws.csv"
best "quintic: 1,000,000 rows x 4 joints" "$bin" quintic -j a_deg=0:90 -j b_m=0:0.48 -j c_deg=0:-90 -j d_deg=0:360 --duration-s 10 --rate-hz 99999.99 -o "$work/q2.csv"
"$bin" synth -m data/tarantula.json --leg leg1 --points 1000000 --sigma-m 0.001 --out-dir "$work/sweep" >/dev/null
best "fit-joint: 1,000,000-point sweep CSV -> axis JSON" "$bin" fit-joint "$work/sweep/leg1.theta1.csv" -o "$work/axis.json" --quiet
awk 'BEGIN { print "t_s,vx_m_s,vy_m_s,omega_deg_s"; for (i = 0; i < 1000000; i++) printf "%.3f,%.4f,%.4f,%.3f\n", i / 1000, 0.3 * sin(i / 5e4), 0.5, 10 * cos(i / 3e4) }' > "$work/twist.csv"
best "maneuverability ik: 1,000,000-row twist CSV -> wheel commands" "$bin" maneuverability ik -m data/tarantula.json --theta1-deg 30 --b2-m 0.2 "$work/twist.csv" -o "$work/wheels.csv"
"$bin" workspace -m data/tarantula.json --constrained --samples 1000000 --quiet -o "$work/cloud.csv"
best "plot workspace: 1,000,000-point cloud -> PNG" "$bin" plot workspace "$work/cloud.csv" --out "$work/cloud.png"

echo "== log export: 1,000,000 JointState messages of 16 joints, against the pure-Python rosbags library"
# The peer: scripts/log_bench.py with rosbags from pip (in target/bench-venv) unless $PYTHON
# names an interpreter that imports it. It also writes the bags (rosbags' writer).
lpy=${PYTHON:-target/bench-venv/bin/python}
if ! "$lpy" -c "import rosbags" 2>/dev/null; then
  echo "bench: installing rosbags into target/bench-venv" >&2
  { [ -x target/bench-venv/bin/python ] || python3 -m venv target/bench-venv; } >&2 \
    && target/bench-venv/bin/python -m pip install -q rosbags numpy >&2 || true
  lpy=target/bench-venv/bin/python
fi
if "$lpy" -c "import rosbags" 2>/dev/null; then
  "$lpy" scripts/log_bench.py write "$work/bags" 1000000
  for bag in joints-mcap joints-db3; do
    export_cmd=("$bin" log export "$work/bags/$bag" -t /joint_states -m data/tarantula.json -q -o "$work/log.csv")
    best "log export: $bag, 1,000,000 messages -> joint CSV" "${export_cmd[@]}"
    rss=$( { /usr/bin/time -f %M "${export_cmd[@]}" >/dev/null; } 2>&1 | tail -1)
    s=$(date +%s%N); "$lpy" scripts/log_bench.py export "$work/bags/$bag" "$work/peer.csv"; t=$(( $(date +%s%N) - s ))
    same=differ; cmp -s "$work/log.csv" "$work/peer.csv" && same="the same table"
    awk -v b="$bag" -v ns="$t" -v rss="$rss" -v same="$same" 'BEGIN {
      printf "  peak memory of log export %.0f MiB; rosbags (one run) %.2f s, %s\n", rss / 1024, ns / 1e9, same }'
  done
else
  echo "rosbags is not importable: no log export comparison"
fi

fi

echo "== tracking: the 129-frame walk at 1280 x 1024 past a wall of 18, then 10, markers (all in view), whole process, decoding included"
frames=$(($(wc -l < data/synthetic/path.csv) - 1))
# the smaller of two times, 0 meaning none yet
least() { awk -v a="$1" -v b="$2" 'BEGIN { print (a == 0 || b < a) ? b : a }'; }
# wall seconds of one run of a command
seconds() { local s; s=$(date +%s%N); "$@" >/dev/null 2>&1; awk -v ns="$(( $(date +%s%N) - s ))" 'BEGIN { printf "%.3f", ns / 1e9 }'; }
echo "   the start of a process alone (tarantula track poses --help): $(seconds "$bin" track poses --help) s"
# The peer: the plain OpenCV-Python loop, with OpenCV 5 from pip (in target/bench-venv) unless
# $PYTHON names an interpreter that imports cv2.
py=${PYTHON:-}
if [ -z "$py" ]; then
  py=target/bench-venv/bin/python
  if ! "$py" -c "import cv2" 2>/dev/null; then
    echo "bench: installing opencv-contrib-python-headless into target/bench-venv" >&2
    python3 -m venv target/bench-venv >&2 && "$py" -m pip install -q opencv-contrib-python-headless numpy >&2 || true
  fi
fi
have_py=false
if "$py" -c "import cv2" 2>/dev/null; then
  have_py=true
  "$py" -c "import cv2; print('the peer: OpenCV-Python', cv2.__version__)"
else
  echo "no Python with OpenCV: no OpenCV-Python comparison"
fi
for wall in "18 0-17 6" "10 0-9 5"; do
  read -r markers ids cols <<< "$wall"
  "$bin" track markers --ids "$ids" --cols "$cols" --gap-mm 200 -o "$work/wall.svg" --map "$work/wall.json"
  # Motion JPEG, H.264 and MPEG-4 part 2 videos, a folder of grey PNG files, its first 24 frames (a short run:
  # the start of the process weighs more), and, made from it by OpenCV when the peer's Python
  # is there, folders of colour PNG files and of JPEG files (quality 95)
  "$bin" track render -c data/paper_camera.yml --map "$work/wall.json" -p data/synthetic/path.csv \
    -o "$work/walk.avi" --fourcc MJPG -q
  "$bin" track render -c data/paper_camera.yml --map "$work/wall.json" -p data/synthetic/path.csv \
    -o "$work/walk.mp4" --fourcc avc1 -q 2>/dev/null || echo "no H.264 encoder: no H.264 video"
  "$bin" track render -c data/paper_camera.yml --map "$work/wall.json" -p data/synthetic/path.csv \
    -o "$work/walk-mpeg4.mp4" --fourcc mp4v -q
  rm -rf "$work/walk-png" "$work/walk-png24" "$work/walk-colour" "$work/walk-jpeg"
  "$bin" track render -c data/paper_camera.yml --map "$work/wall.json" -p data/synthetic/path.csv \
    -o "$work/walk-png" -q
  mkdir -p "$work/walk-png24"
  for k in $(seq 0 23); do cp "$work/walk-png/$(printf 'frame_%06d.png' "$k")" "$work/walk-png24/"; done
  if $have_py; then
    "$py" - "$work/walk-png" "$work/walk-colour" "$work/walk-jpeg" <<'PY'
import cv2, os, sys
grey, colour, jpeg = sys.argv[1:]
os.makedirs(colour); os.makedirs(jpeg)
for name in sorted(os.listdir(grey)):
    if name.endswith(".png"):
        bgr = cv2.cvtColor(cv2.imread(os.path.join(grey, name), cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR)
        cv2.imwrite(os.path.join(colour, name), bgr)
        cv2.imwrite(os.path.join(jpeg, name[:-4] + ".jpg"), bgr, [cv2.IMWRITE_JPEG_QUALITY, 95])
PY
  fi
  for video in "$work/walk.avi" "$work/walk.mp4" "$work/walk-mpeg4.mp4" "$work/walk-png" "$work/walk-png24" "$work/walk-colour" "$work/walk-jpeg"; do
    [ -e "$video" ] || continue
    track=("$bin" track poses "$video" -c data/paper_camera.yml --map "$work/wall.json" -q -o "$work/poses.csv")
    frames_in=$video
    n=$frames
    if [ -d "$video" ]; then
      track+=(--fps 30)
      ext=png; [ "${video##*/}" = walk-jpeg ] && ext=jpg
      frames_in="$video/frame_%06d.$ext" # OpenCV reads an image sequence by its pattern
      n=$(find "$video" -name "frame_*" | wc -l)
    fi
    loop=("$py" scripts/vision_opencv_loop.py "$frames_in" "$work/wall.json" data/paper_camera.yml)
    echo "$markers markers, ${video##*/}:"
    # Paired runs: each round times the default, --corners subpix and the loop back to back (the
    # machine's load changes slowly); the best of 5 rounds of each. On both cores, then pinned to one.
    for cores in 2 1; do
      pin=(); [ "$cores" = 1 ] && pin=(taskset -c 0)
      best_e=0; best_s=0; best_l=0
      for _ in 1 2 3 4 5; do
        e=$(seconds "${pin[@]}" "${track[@]}")
        s=$(seconds "${pin[@]}" "${track[@]}" --corners subpix)
        l=0; $have_py && l=$(seconds "${pin[@]}" "${loop[@]}")
        best_e=$(least "$best_e" "$e"); best_s=$(least "$best_s" "$s"); best_l=$(least "$best_l" "$l")
      done
      awk -v c="$cores" -v f="$n" -v e="$best_e" -v s="$best_s" -v l="$best_l" -v load="$(cut -d' ' -f1 /proc/loadavg)" 'BEGIN {
        printf "  %d core(s), load %s: track poses %.2f s (%.1f frames/s), --corners subpix %.2f s", c, load, e, f / e, s
        if (l > 0) printf "; OpenCV-Python loop %.2f s: track poses %.2fx its throughput, subpix %.2fx", l, l / e, l / s
        printf "\n" }'
    done
  done
done

echo "== tracking a photo set: 120 independent random views at 1280 x 1024 of a wall of 18, then 10, markers at 4-5 m (any roll, up to 20 deg off the wall's normal), textured surroundings (30 grey levels), grey PNG files"
for wall in "18 0-17 6" "10 0-9 5"; do
  read -r markers ids cols <<< "$wall"
  "$bin" track markers --ids "$ids" --cols "$cols" --gap-mm 200 -o "$work/wall.svg" --map "$work/wall.json"
  python3 scripts/vision_random_views.py data/paper_camera.yml "$work/wall.json" 120 "$work/views.csv" --seed "$markers"
  rm -rf "$work/views-png"
  "$bin" track render -c data/paper_camera.yml --map "$work/wall.json" -p "$work/views.csv" \
    -o "$work/views-png" --texture 30 -q
  track=("$bin" track poses "$work/views-png" -c data/paper_camera.yml --map "$work/wall.json" --fps 30 -q -o "$work/poses.csv")
  loop=("$py" scripts/vision_opencv_loop.py "$work/views-png/frame_%06d.png" "$work/wall.json" data/paper_camera.yml)
  echo "$markers markers, random views:"
  for cores in 2 1; do
    pin=(); [ "$cores" = 1 ] && pin=(taskset -c 0)
    best_e=0; best_l=0
    for _ in 1 2 3 4 5; do
      e=$(seconds "${pin[@]}" "${track[@]}")
      l=0; $have_py && l=$(seconds "${pin[@]}" "${loop[@]}")
      best_e=$(least "$best_e" "$e"); best_l=$(least "$best_l" "$l")
    done
    awk -v c="$cores" -v e="$best_e" -v l="$best_l" -v load="$(cut -d' ' -f1 /proc/loadavg)" 'BEGIN {
      printf "  %d core(s), load %s: track poses %.2f s (%.1f frames/s)", c, load, e, 120 / e
      if (l > 0) printf "; OpenCV-Python loop %.2f s: track poses %.2fx its throughput", l, l / e
      printf "\n" }'
  done
done

echo "== inverse kinematics: Robotics Toolbox for Python's ikine_LM on the chain of benches/ik.rs"
py=${PYTHON:-python3}
if "$py" -c "import roboticstoolbox" 2>/dev/null; then
  "$py" scripts/ik_rtb_compare.py data/tarantula.json 200
else
  echo "roboticstoolbox-python is not importable by $py (pip install roboticstoolbox-python; PYTHON= picks the interpreter): no ikine_LM comparison"
fi
