#!/usr/bin/env bash
# Builds and runs every benchmark executable (test/bench/*.cpp). Each prints its figures and
# the ratio to a baseline measured in the same run.
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
monoquad_build
for b in "$WS"/devel/lib/monoquad/bench_*; do
  [ -x "$b" ] || continue
  echo "=== $(basename "$b") ==="
  "$b"
done
