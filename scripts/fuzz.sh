#!/usr/bin/env bash
# Builds the libFuzzer targets of test/fuzz (clang-14, -fsanitize=fuzzer,address,undefined, the
# core libraries alone: MONOQUAD_CORE_ONLY) in a build folder of their own and runs each for a
# bounded time from its seed corpus (issue 15). One line per target: executions, corpus size,
# crashes; then "N clean, N crashed".
#   bash scripts/fuzz.sh            # 60 s per target
#   bash scripts/fuzz.sh 600 fuzz_params   # 10 minutes, one target
# A crash leaves its input in <dir>/crashes/<target>/: fix the code, then keep the input as a
# regression (test/fuzz/regressions/<target>/, replayed by test_fuzz in every build).
# Environment: MONOQUAD_FUZZ_DIR (default build/fuzz), MONOQUAD_JOBS (compile jobs, default 1).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
OUT=${MONOQUAD_FUZZ_DIR:-$ROOT/build/fuzz}
SECONDS_PER_TARGET=${1:-60}
shift || true
bash "$ROOT/scripts/install_deps.sh" fuzz  # with clang-14 and its sanitizer runtimes
mkdir -p "$OUT/logs"

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$ROOT"/test/fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
# The libraries get the sanitizers and libFuzzer's coverage hooks; the fuzz binaries link
# libFuzzer itself (test/fuzz/CMakeLists.txt). Every sanitizer report aborts: libFuzzer keeps the input.
source "$ROOT/scripts/core_build.sh"
core_build "$OUT" "common;attitude;fusion;control;vo;planning" "fuzzer-no-link,address,undefined" \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DMONOQUAD_FUZZ=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -fno-sanitize-recover=all" -- "${targets[@]}"

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
clean=0 crashed=0
for t in "${targets[@]}"; do
  name=${t#fuzz_}
  corpus="$OUT/corpus/$name"  # grows run after run; the checked-in seeds stay small
  crashes="$OUT/crashes/$name"
  mkdir -p "$corpus" "$crashes"
  cp -n "$ROOT/test/fuzz/corpus/$name/"* "$corpus/" 2>/dev/null || true
  [ "$name" = params ] && cp -n "$ROOT"/config/*.yaml "$corpus/"
  before=$(ls "$crashes" | wc -l)
  log="$OUT/logs/$t.log"
  # One process, bounded time, memory and time per input; -fork would hide a slow leak.
  (cd "$ROOT" && "$OUT/build/bin/$t" "$corpus" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 \
     -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 -artifact_prefix="$crashes/") >"$log" 2>&1 || true
  execs=$(grep -oE 'stat::number_of_executed_units: [0-9]+' "$log" | grep -oE '[0-9]+$' || echo "?")
  found=$(( $(ls "$crashes" | wc -l) - before ))
  if [ "$found" -eq 0 ] && grep -q "stat::number_of_executed_units" "$log"; then
    clean=$((clean + 1)); verdict=clean
  else
    crashed=$((crashed + 1)); verdict="CRASHED (see $log, inputs in $crashes)"
    grep -m3 -E "ERROR: |runtime error:|fuzz: violated|deadly signal" "$log" | sed 's/^/    /' || true
  fi
  echo "$t: $verdict, $execs executions in $SECONDS_PER_TARGET s, corpus $(ls "$corpus" | wc -l) inputs"
done
echo "$clean clean, $crashed crashed"
[ "$crashed" -eq 0 ]
