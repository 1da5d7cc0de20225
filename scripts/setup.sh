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
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi
command -v cargo >/dev/null || { echo "setup: cargo not found: install Rust first" >&2; exit 1; }
cargo build --release --quiet
