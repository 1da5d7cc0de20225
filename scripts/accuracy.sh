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
