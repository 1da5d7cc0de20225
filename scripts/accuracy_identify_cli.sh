#!/usr/bin/env bash
# The identification pipeline of the README through the command line with default options:
# synth -> fit-joint -> extract-dh (geometric, then --refine) for leg 1 of the nominal model at
# 0.1, 1, 3 and 5 mm noise, 20 seeds each, positions only and with 0.05 deg orientations; then
# 1 mm with 5 % gross outliers (0.1 m per coordinate, and 15 deg per axis in the orientations)
# and short sweeps (20 deg). Prints how many runs succeeded, how many fit-joint warnings they
# gave, and the RMS wheel-position error along the limit sweep (the model is its own nominal,
# so the wheel difference is the identification's error).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${TARANTULA:-target/release/tarantula}
[ -x "$bin" ] || cargo build --release --quiet -p tarantula
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
model=data/tarantula.json
rms() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['report']['wheel_difference']['rms_m'])" "$1"; }
printf '%-9s %-13s %-17s %5s %5s %14s %14s\n' sigma_mm orientations data ok warn geometric_mm refined_mm
# one row: sigma (m), orientation sigma (deg or none), label, extra synth options
row() {
  local sigma=$1 poses=$2 label=$3; shift 3
  ok=0; sg=0; sr=0; warn=0
  for seed in $(seq 1 20); do
      extra=("$@"); [ "$poses" = none ] || extra+=(--sigma-deg "$poses")
      d="$work/$seed"; rm -rf "$d"; mkdir -p "$d"
      "$bin" synth --model $model --leg leg1 --sigma-m $sigma --seed $seed --out-dir "$d" "${extra[@]}"
      fail=0
      for j in theta1 b2 theta3 theta4; do
        "$bin" fit-joint -q "$d/leg1.$j.csv" -o "$d/leg1.$j.json" 2>"$work/fit.err" || fail=1
        warn=$((warn + $(grep -c warning "$work/fit.err" || true)))
        cat "$work/fit.err" >> "$work/errors"
      done
      [ $fail = 0 ] || continue
      common=("$d"/leg1.{theta1,b2,theta3,theta4}.json --tool "$d/leg1.tool.csv" --home "$d/leg1.home.csv"
        --name leg1 --nominal $model --wheel-diff "$d/wd.csv")
      "$bin" extract-dh "${common[@]}" -o "$d/g.json" 2>>"$work/errors" || continue
      "$bin" extract-dh "${common[@]}" --refine "$d"/leg1.{theta1,b2,theta3,theta4}.csv -o "$d/r.json" 2>>"$work/errors" || continue
      ok=$((ok + 1))
      sg=$(python3 -c "print($sg + $(rms "$d/g.json")**2)")
      sr=$(python3 -c "print($sr + $(rms "$d/r.json")**2)")
    done
  python3 -c "
import math; ok=$ok
print('%-9s %-13s %-17s %2d/20 %5d %14.2f %14.2f' % ($sigma*1e3, '$poses', '$label', ok, $warn, math.sqrt($sg/max(ok,1))*1e3, math.sqrt($sr/max(ok,1))*1e3))"
}
# SIGMAS="0.003 0.005" runs only those clean rows; ROWS=extra runs only the outlier and short rows.
if [ "${ROWS:-all}" != extra ]; then
  for sigma in ${SIGMAS:-0.0001 0.001 0.003 0.005}; do
    for poses in none 0.05; do row $sigma $poses clean; done
  done
fi
for poses in none 0.1; do
  row 0.001 $poses "5% outliers" --outliers 0.05 --outlier-sigma-m 0.1 --outlier-sigma-deg 15
  row 0.001 $poses "clean, same seeds"
  row 0.001 $poses "20 deg sweeps" --span-deg 20
done
if [ -s "$work/errors" ]; then echo "errors:"; sort "$work/errors" | uniq -c | head; fi
