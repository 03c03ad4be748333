#!/usr/bin/env bash
# The whole test suite, from a fresh clone: lint, every test (release: the oracle tests
# iterate hundreds of thousands of poses), and a compile of every benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check
step "cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
step "cargo test (release)"
cargo test --workspace --release -- --nocapture
step "benchmarks compile"
cargo bench --workspace --no-run
