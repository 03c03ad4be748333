#!/usr/bin/env bash
# The whole test suite, from a fresh clone: lint, every test (release: the oracle tests
# iterate hundreds of thousands of poses), the live MuJoCo cross-check (Python venv made
# here), and a compile of every benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
exec < <(:)   # an empty stdin that no other process can write into (see below)

step() { printf '\n==> %s\n' "$*"; }

# Some container images ship /dev/null as a plain file. Every child process that writes to
# "null" (a build script silencing a compiler probe, say) then leaves text in it, and the
# next cargo reads that text back as the source of its own rustc probe (cargo feeds the
# probe /dev/null as stdin) and stops with "failed to run `rustc` to learn about
# target-specific information". Emptying it before each cargo command makes the run
# independent of what ran before.
if [ ! -c /dev/null ]; then
    echo "note: /dev/null is not a character device here; it is emptied before each cargo command"
    cargo() { : > /dev/null; command cargo "$@"; }
    export -f cargo
fi

step "cargo fmt --check"
cargo fmt --all -- --check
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
