#!/usr/bin/env bash
# The whole test suite, from a fresh clone: lint, every test (release: the oracle tests
# iterate hundreds of thousands of poses), the live MuJoCo cross-check (Python venv made
# here), and a compile of every benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
exec < /dev/null

step() { printf '\n==> %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check
# The release build first: on this machine a build started right after `cargo clippy` has
# seen its rustc probe fail (cargo's "failed to run `rustc` to learn about target-specific
# information"), one started first never has.
step "cargo test (release)"
cargo test --workspace --release -- --nocapture
step "cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
step "MuJoCo cross-check (live; creates .venv with mujoco-core 4.0.1 on first run)"
bash tests/mujoco/run.sh
step "README commands (the main job, short; the report in quick mode)"
cargo run --release --bin impact -- run fixtures/scenes/pyramid.ron --steps 60
cargo run --release --bin impact -- report accuracy --quick -o target/report-quick
step "complex-shape fixtures, whole, through impact run (heightfield, 20k-triangle bowl, compounds)"
for scene in terrain mesh_bowl compounds; do
    cargo run --release --bin impact -- run "fixtures/scenes/$scene.ron"
done
step "the game-loop example (10 s of play: platform, trigger, picking, spawns, removals)"
cargo run --release -p impact-sim --example game_loop -- --frames 600 --record target/game_loop.rec
cargo run --release --bin impact -- replay target/game_loop.rec
step "benchmarks compile"
cargo bench --workspace --no-run
