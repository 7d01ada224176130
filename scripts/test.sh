#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs every gtest and rostest and ends
# with one line "N passed, N failed, N skipped". Exit status 0 only when nothing failed.
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
monoquad_build
monoquad_build tests
results="$WS/build/test_results"
rm -rf "$results"
echo "monoquad: running tests"
set +e
(cd "$WS" && catkin_make run_tests -j1 -k -DPYTHON_EXECUTABLE=/usr/bin/python3) >"$MONOQUAD_BUILD_DIR/test.log" 2>&1
set -e
/usr/bin/python3 "$MONOQUAD_ROOT/scripts/summarize_tests.py" "$results"
