#!/usr/bin/env bash
# Accuracy reports: every accuracy_*.rs example of both packages (examples/, vision/examples/),
# run in release mode on simulated ground truth.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
for f in examples/accuracy_*.rs vision/examples/accuracy_*.rs; do
  [ -e "$f" ] || continue
  name=$(basename "$f" .rs)
  echo "== $name"
  cargo run --release --quiet --example "$name" -- "$@"
done
echo "== identification through the command line"
scripts/accuracy_identify_cli.sh
# The URDF export against Robotics Toolbox for Python's URDF reader, where it is installed
# (`pip install roboticstoolbox-python`; PYTHON names the interpreter, python3 by default).
py=${PYTHON:-python3}
if "$py" -c "import roboticstoolbox" 2>/dev/null; then
  echo "== accuracy_urdf"
  PATH="$PWD/target/release:$PATH" "$py" scripts/accuracy_urdf.py
else
  echo "== accuracy_urdf: skipped (no roboticstoolbox for $py)"
fi
