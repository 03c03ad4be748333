#!/usr/bin/env bash
# Instructions per call of the contact/<shape>_trimesh and contact/<shape>_heightfield
# benchmark groups, impact vs parry3d on the same poses, counted by callgrind (stable on
# a busy machine, unlike wall clock). Prints a markdown table.
# Usage: bash scripts/complex_contact_counts.sh [CALLS]   (default 2560; needs valgrind)
set -euo pipefail
cd "$(dirname "$0")/.."
calls="${1:-2560}"
cargo build --release --example complex_contact_profile >/dev/null 2>&1
bin="${CARGO_TARGET_DIR:-target}/release/examples/complex_contact_profile"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
count() {
  valgrind --tool=callgrind --toggle-collect='*complex_contact_profile*measured*' \
    --callgrind-out-file="$tmp/out" "$bin" "$1" "$2" "$3" "$calls" >/dev/null 2>&1
  awk '/^summary:|^totals:/ { print $2; exit }' "$tmp/out"
}
echo "| group | impact (instr./call) | parry3d (instr./call) | parry3d / impact |"
echo "|---|---:|---:|---:|"
for shape in sphere capsule box convex; do
  for surface in trimesh heightfield; do
    ours="$(count "$shape" "$surface" impact)"
    theirs="$(count "$shape" "$surface" parry3d)"
    awk -v g="contact/${shape}_${surface}" -v a="$ours" -v b="$theirs" -v n="$calls" \
      'BEGIN { printf "| %s | %.0f | %.0f | %.2f× |\n", g, a / n, b / n, b / a }'
  done
done
