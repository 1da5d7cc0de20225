#!/usr/bin/env bash
# Sets up if needed, then runs every check: format, lints, unit, integration and command tests.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release
