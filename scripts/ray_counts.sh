#!/usr/bin/env bash
# Instructions per first-hit ray of the accel/<mesh>/ray_first_* benchmark groups:
# impact's bvh-aabb, parry3d's TriMesh and obvhs's CWBVH on the same meshes and rays,
# counted by callgrind (stable on a busy machine, unlike wall clock). Prints a markdown
# table. Usage: bash scripts/ray_counts.sh   (needs valgrind; ~10 minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --example ray_profile >/dev/null 2>&1
bin="${CARGO_TARGET_DIR:-target}/release/examples/ray_profile"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
rays=65536
echo "| mesh | rays | impact | parry3d | obvhs | parry3d / impact | obvhs / impact |"
echo "|---|---|---:|---:|---:|---:|---:|"
for mesh in teapot-in-stadium terrain torus; do
  for side in impact parry3d obvhs; do
    valgrind --tool=callgrind --collect-atstart=no \
      --toggle-collect='*ray_profile*measured*' \
      --callgrind-out-file="$tmp/$side" "$bin" "$mesh" "$side" >/dev/null 2>&1
    callgrind_annotate --inclusive=yes "$tmp/$side" 2>/dev/null >"$tmp/$side.txt"
  done
  for kind in coherent incoherent; do
    count() {
      awk -v f="ray_profile::measured_$kind" \
        '$0 ~ f" " { gsub(",", "", $1); print $1; exit }' "$tmp/$1.txt"
    }
    a="$(count impact)"; b="$(count parry3d)"; c="$(count obvhs)"
    awk -v m="$mesh" -v k="$kind" -v a="$a" -v b="$b" -v c="$c" -v n="$rays" \
      'BEGIN { printf "| %s | %s | %.0f | %.0f | %.0f | %.2f× | %.2f× |\n", m, k, a / n, b / n, c / n, b / a, c / a }'
  done
done
