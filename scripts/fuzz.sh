#!/usr/bin/env bash
# Coverage-guided fuzzing of every target for SECONDS each (default 60), with libFuzzer
# on the stable toolchain: libfuzzer-sys builds libFuzzer from source (needs a C++
# compiler) and rustc's sanitizer-coverage passes, which are stable flags, instrument the
# code. Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
#
# Each target starts from its committed inputs (fixtures/fuzz/<target>/, read only) and
# grows a working corpus in target/fuzz/corpus/<target>/. Crashes, leaks, timeouts and
# out-of-memory inputs land in target/fuzz/artifacts/<target>/; once fixed, each is
# copied into fixtures/fuzz/<target>/ under a name saying what it was, where the test
# command replays it. Each target's figures (seconds, executions, crash files) are
# written to target/fuzz/summary/<target>.tsv and all of them printed at the end; two
# runs on disjoint target lists may go side by side. Exits non-zero if a target crashed.
# FUZZ_RUNS=N stops each target after N executions instead (SECONDS still bounds it):
# the campaigns behind docs/reliability.md's execution counts were run that way.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-60}"
shift || true
all=(scene_ron recording xcheck_scene xcheck_result obj_mesh rays_file points_file volumes contact toi)
if [ "$#" -eq 0 ]; then targets=("${all[@]}"); else targets=("$@"); fi

host="$(rustc -vV | sed -n 's/^host: //p')"
export CARGO_TARGET_DIR="$PWD/target/fuzz/build"
# --target keeps the flags off build scripts and proc macros; --cfg fuzzing as cargo-fuzz.
export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing -Cdebug-assertions -Coverflow-checks"
cargo build --release -p impact-fuzz --features libfuzzer --bins --target "$host"

mkdir -p target/fuzz/summary
failed=0
for t in "${targets[@]}"; do
  corpus="target/fuzz/corpus/$t"
  artifacts="target/fuzz/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  log="target/fuzz/$t.log"
  set +e
  "$CARGO_TARGET_DIR/$host/release/$t" "$corpus" "fixtures/fuzz/$t" \
    -max_total_time="$seconds" ${FUZZ_RUNS:+-runs="$FUZZ_RUNS"} -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$artifacts/" -print_final_stats=1 > "$log" 2>&1
  rc=$?
  set -e
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  crashes="$(find "$artifacts" -type f | wc -l)"
  printf '%s\t%s\t%s\t%s\n' "$t" "$seconds" "${execs:-?}" "$crashes" > "target/fuzz/summary/$t.tsv"
  printf '%-14s %10s executions  %s crash files  (exit %s, log %s)\n' "$t" "${execs:-?}" "$crashes" "$rc" "$log"
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then failed=1; fi
done
{ printf 'target\tseconds\texecutions\tcrash_files\n'; cat target/fuzz/summary/*.tsv; } | column -t
exit "$failed"
