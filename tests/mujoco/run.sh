#!/usr/bin/env bash
# The live MuJoCo cross-check (docs/mujoco.md): creates .venv at the repository root if missing,
# runs our collision detection (`impact contacts`, the CLI) and MuJoCo (mujoco-core 4.0.1) on
# every scene in fixtures/xcheck/, compares them (tests/mujoco/README.md), and fails if
# MuJoCo's fresh results differ from the committed ones in fixtures/mujoco/.
#   tests/mujoco/run.sh            check
#   tests/mujoco/run.sh --update   rewrite fixtures/mujoco/ from fresh MuJoCo runs
set -euo pipefail
cd "$(dirname "$0")/../.."

update=0
[[ "${1:-}" == "--update" ]] && update=1

if [[ ! -x .venv/bin/python ]] || ! .venv/bin/python -c 'import mujoco' 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/pip install -q -r tests/mujoco/requirements.txt
fi

cargo build --release -q -p impact-cli
impact="${CARGO_TARGET_DIR:-target}/release/impact"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

status=0
for scene in fixtures/xcheck/*.json; do
    name=$(basename "$scene" .json)
    committed=fixtures/mujoco/$name.result.json
    "$impact" contacts "$scene" -o "$work/$name.ours.json"
    .venv/bin/python tests/mujoco/xcheck.py run "$scene" -o "$work/$name.mujoco.json"
    if [[ $update == 1 ]]; then
        mkdir -p fixtures/mujoco
        cp "$work/$name.mujoco.json" "$committed"
    elif ! .venv/bin/python tests/mujoco/xcheck.py same "$work/$name.mujoco.json" "$committed"; then
        echo "MuJoCo's result for $scene differs from $committed (run tests/mujoco/run.sh --update after checking why)"
        status=1
    fi
    .venv/bin/python tests/mujoco/xcheck.py compare "$scene" "$work/$name.ours.json" "$work/$name.mujoco.json" || status=1
done
exit $status
