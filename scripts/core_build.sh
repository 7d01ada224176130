# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: configures and builds the core libraries
# and the named targets without ROS (MONOQUAD_CORE_ONLY) in a folder of their own.
#   core_build OUT MODULES SANITIZE [extra cmake arguments...] -- TARGET...
# OUT gets build/ (binaries in build/bin) and logs/; MONOQUAD_JOBS compile jobs (default 1).
# On a failure the log's tail goes to stderr and the function returns 1.
core_build() {
  local out=$1 modules=$2 sanitize=$3
  shift 3
  local cmake_args=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do cmake_args+=("$1"); shift; done
  shift  # the "--"
  mkdir -p "$out/build" "$out/logs"
  cmake -S "$ROOT" -B "$out/build" -DMONOQUAD_CORE_ONLY=ON -DMONOQUAD_SANITIZE="$sanitize" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_RUNTIME_OUTPUT_DIRECTORY="$out/build/bin" \
    -DMONOQUAD_MODULES="$modules" "${cmake_args[@]}" >"$out/logs/configure.log" 2>&1 || {
    tail -20 "$out/logs/configure.log" >&2; return 1; }
  echo "core_build: $* with -fsanitize=$sanitize in $out/build"
  cmake --build "$out/build" -j"${MONOQUAD_JOBS:-1}" --target "$@" >"$out/logs/build.log" 2>&1 || {
    grep -E "error" "$out/logs/build.log" | head -20 >&2; tail -20 "$out/logs/build.log" >&2; return 1; }
}
