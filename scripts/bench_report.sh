#!/usr/bin/env bash
# Runs the criterion benchmarks docs/performance.md quotes and prints their tables (markdown).
# Usage: bash scripts/bench_report.sh [overlap|contact|broad|step ...]   (default: all present)
# Takes minutes per bench on 2 cores; run it on a quiet machine.
set -euo pipefail
cd "$(dirname "$0")/.."
benches=("$@")
if [ ${#benches[@]} -eq 0 ]; then
  for b in overlap contact broad step; do [ -f "benches/$b.rs" ] && benches+=("$b"); done
fi
for b in "${benches[@]}"; do
  cargo bench --bench "$b" >/dev/null 2>&1
  case "$b" in
    overlap) python3 scripts/bench_table.py overlap; echo; python3 scripts/bench_table.py ray ;;
    *) python3 scripts/bench_table.py "$b" ;;
  esac
  echo
done
