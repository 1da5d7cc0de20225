#!/usr/bin/env bash
# Installs what a fresh Debian 12 machine lacks to build the whole toolkit, then builds it.
# Idempotent: does nothing but the build when everything is there.
set -euo pipefail
cd "$(dirname "$0")/.."

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"

# A machine whose /dev/null is a regular file (seen on some sandboxes) breaks the build: whatever
# is written to it is read back by cargo's compiler probes, which take their input from it.
if [ ! -c /dev/null ]; then
  echo "setup: /dev/null is not the null device; recreating it" >&2
  $sudo mknod -m 666 /dev/null.new c 1 3
  $sudo mv -f /dev/null.new /dev/null
fi

packages=(pkg-config clang libclang-dev libopencv-dev libopencv-contrib-dev liburdfdom-tools)
# FFmpeg's libraries, which tarantula-track decodes and writes videos with
packages+=(libavcodec-dev libavformat-dev libavutil-dev libswscale-dev)
missing=()
# the scripts (demo, README and demo checks) use python3 and its standard library only
packages+=(python3)
# a C compiler and the C library's headers: the SQLite that rusqlite bundles, and zstd and lz4
# for MCAP's compressed chunks, are compiled from source with the toolkit
packages+=(gcc libc6-dev)
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  # the package manager's own output goes to a log, shown only when it fails
  log=$(mktemp "${TMPDIR:-/tmp}/tarantula-setup.XXXXXX.log")
  echo "setup: installing ${missing[*]} with apt-get: OpenCV 4.6 with contrib (aruco), FFmpeg and clang for tarantula-track's bindings, and what the scripts and tests use (log: $log)" >&2
  if ! { $sudo apt-get update && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"; } \
      > "$log" 2>&1 < /dev/null; then
    cat "$log" >&2
    echo "setup: apt-get failed (its output above, also in $log)" >&2
    exit 1
  fi
  rm -f "$log"
fi
command -v cargo >/dev/null || { echo "setup: cargo not found: install Rust first" >&2; exit 1; }
bin="${CARGO_TARGET_DIR:-target}/release"
if [ ! -x "$bin/tarantula" ] || [ ! -x "$bin/tarantula-track" ]; then
  echo "setup: building the release binaries (the first build takes several minutes)" >&2
fi
cargo build --release --quiet
echo "setup: built tarantula and tarantula-track (release) in $bin/" >&2
