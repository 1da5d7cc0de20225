#!/usr/bin/env bash
# Installs both programs, tarantula and tarantula-track (which `tarantula track` runs), into
# PREFIX/bin (default ~/.local), with shell completions and man pages where the program
# can write them (`tarantula completions SHELL`, `tarantula man -o DIR`).
#   scripts/install.sh [PREFIX]
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -le 1 ] && [ "${1:-}" != "-h" ] && [ "${1:-}" != "--help" ] || {
  echo "usage: scripts/install.sh [PREFIX]   (default ~/.local: programs in PREFIX/bin)" >&2
  exit 2
}
prefix=${1:-$HOME/.local}
scripts/setup.sh
bin="${CARGO_TARGET_DIR:-target}/release"
mkdir -p "$prefix/bin"
install -m 755 "$bin/tarantula" "$bin/tarantula-track" "$prefix/bin/"
t="$prefix/bin/tarantula"
extras=()
if "$t" completions bash > /dev/null 2>&1; then
  for shell_dir in bash:share/bash-completion/completions/tarantula zsh:share/zsh/site-functions/_tarantula \
      fish:share/fish/vendor_completions.d/tarantula.fish; do
    shell=${shell_dir%%:*} file="$prefix/${shell_dir#*:}"
    mkdir -p "$(dirname "$file")"
    "$t" completions "$shell" > "$file"
  done
  extras+=("bash, zsh and fish completions under $prefix/share")
fi
if "$t" man --help > /dev/null 2>&1; then
  mkdir -p "$prefix/share/man/man1"
  "$t" man -o "$prefix/share/man/man1" > /dev/null
  extras+=("man pages in $prefix/share/man/man1")
fi
summary="install: tarantula and tarantula-track in $prefix/bin"
for e in "${extras[@]}"; do summary+="; $e"; done
echo "$summary"
case ":$PATH:" in
  *":$prefix/bin:"*) ;;
  *) echo "install: $prefix/bin is not on the PATH; add it, e.g. export PATH=\"$prefix/bin:\$PATH\"" ;;
esac
