#!/usr/bin/env bash
# Benchmarks: the library's criterion benchmarks, then whole commands on large generated inputs.
# Prints one line per figure. `scripts/bench.sh --quick` skips the criterion part.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
bin=target/release/tarantula
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "machine: $(nproc) cores, $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"

if [ "${1:-}" != "--quick" ]; then
  for b in benches/*.rs; do
    name=$(basename "$b" .rs)
    echo "== criterion: $name"
    cargo bench --quiet --bench "$name" -- --warm-up-time 1 --measurement-time 3 2>/dev/null \
      | grep -E '^[a-z].*time:|thrpt:' || true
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

echo "== commands (best of 3)"
"$bin" quintic -j leg1.theta1_deg=0:90 -j leg1.b2_m=0:0.48 -j leg1.theta3_deg=0:-90 -j leg1.theta4_deg=0:360 \
  --duration-s 10 --rate-hz 99999.99 -o "$work/q.csv"
cut -d, -f1,2,5,8,11 "$work/q.csv" > "$work/joints-1m.csv"
best "fk: 1,000,000-row joint CSV -> pose CSV (file)" "$bin" fk -m data/tarantula.json --legs leg1 "$work/joints-1m.csv" -o "$work/poses.csv"
best "workspace: 10,000,000 constrained samples, summary" "$bin" workspace -m data/tarantula.json --constrained --samples 10000000 --summary "$work/s.json" --summary-only
best "workspace: 1,000,000 samples x 4 legs -> point CSV (file)" "$bin" workspace -m data/tarantula.json --constrained --samples 1000000 -o "$work/ws.csv"
best "quintic: 1,000,000 rows x 4 joints" "$bin" quintic -j a_deg=0:90 -j b_m=0:0.48 -j c_deg=0:-90 -j d_deg=0:360 --duration-s 10 --rate-hz 99999.99 -o "$work/q2.csv"
for extra in scripts/bench.d/*.sh; do
  [ -e "$extra" ] || continue
  # shellcheck source=/dev/null
  source "$extra"
done
