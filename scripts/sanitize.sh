#!/usr/bin/env bash
# Builds the core libraries and their gtests (no ROS: MONOQUAD_CORE_ONLY) with sanitizers in a
# build folder of their own and runs every gtest binary under them (issue 15). One line per
# binary, then "N passed, N failed".
#   bash scripts/sanitize.sh                     # AddressSanitizer (+ leaks) and UBSan, every module
#   MONOQUAD_SANITIZE=thread bash scripts/sanitize.sh test_vo   # ThreadSanitizer, the VO's threads
# Arguments: the gtest binaries to build and run (default: every module's test_<module>); a
# sanitizer report fails the binary. Environment: MONOQUAD_SANITIZE (default address,undefined),
# MONOQUAD_SANITIZE_DIR (default build/sanitize_<sanitizers>), MONOQUAD_JOBS (default 1),
# MONOQUAD_MODULES (default all).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
SANITIZE=${MONOQUAD_SANITIZE:-address,undefined}
OUT=${MONOQUAD_SANITIZE_DIR:-$ROOT/build/sanitize_${SANITIZE//,/_}}
bash "$ROOT/scripts/install_deps.sh"
mkdir -p "$OUT/logs"

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  modules=${MONOQUAD_MODULES:-all}
  if [ "$modules" = all ]; then
    modules="common sim attitude fusion control vo planning"
    targets+=(test_fuzz)  # the fuzz targets over their checked-in inputs (test/fuzz)
  fi
  for m in ${modules//;/ }; do targets+=("test_$m"); done
fi
# -O1 keeps the stacks readable and the run fast enough; the sanitizers need no NDEBUG build.
source "$ROOT/scripts/core_build.sh"
core_build "$OUT" "${MONOQUAD_MODULES:-all}" "$SANITIZE" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -- "${targets[@]}"

# Leaks are errors; a report stops the binary with a non-zero status, so it fails. The
# suppressions name reports inside libraries the project does not build (their code is not
# instrumented, so the sanitizers misread it).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
supp="$ROOT/scripts/sanitize_suppressions"
[ -f "$supp/lsan.txt" ] && export LSAN_OPTIONS="suppressions=$supp/lsan.txt"
[ -f "$supp/tsan.txt" ] && TSAN_OPTIONS="$TSAN_OPTIONS:suppressions=$supp/tsan.txt"
passed=0 failed=0
for t in "${targets[@]}"; do
  log="$OUT/logs/$t.log"
  start=$(date +%s)
  if (cd "$ROOT" && "$OUT/build/bin/$t") >"$log" 2>&1; then
    passed=$((passed + 1)); verdict=passed
  else
    failed=$((failed + 1)); verdict="FAILED (see $log)"
  fi
  echo "$t ($SANITIZE): $verdict, $(grep -m1 -oE '[0-9]+ tests? from [0-9]+ test (suites|cases) ran' "$log" || echo "no gtest summary"), $(( $(date +%s) - start )) s"
  [ "$verdict" = passed ] || grep -m5 -E "ERROR: (Address|Leak)Sanitizer|runtime error:|WARNING: ThreadSanitizer|\[  FAILED  \]" "$log" | sed 's/^/    /' || true
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
