# Sourced by the entry scripts: builds the catkin workspace (in a folder git ignores) and
# sources it. MONOQUAD_BUILD_DIR moves the workspace; MONOQUAD_MODULES builds a subset.
set -euo pipefail
MONOQUAD_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
MONOQUAD_BUILD_DIR="${MONOQUAD_BUILD_DIR:-$MONOQUAD_ROOT/build}"
# The workspace folder starts with a dot: roslaunch walks the package folder (following the
# workspace's symlink back to it) to find launch files and scripts, and skips dot folders.
WS="$MONOQUAD_BUILD_DIR/.ws"
# Debian's ROS tools want Debian's python, not the machine's default one.
export PATH="/usr/bin:$PATH"
export ROS_HOME="${ROS_HOME:-$MONOQUAD_BUILD_DIR/ros_home}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$ROS_HOME/log}"
mkdir -p "$ROS_LOG_DIR"
# A master port of this workspace's own: two runs on one machine (two checkouts, CI next to a
# developer) on the default 11311 would join each other's graphs. roslaunch starts its master on
# the port of ROS_MASTER_URI; rostest picks a free one anyway.
if [ -z "${ROS_MASTER_URI:-}" ]; then
  export ROS_MASTER_URI="http://localhost:$((11311 + $(printf '%s' "$MONOQUAD_BUILD_DIR" | cksum | cut -d' ' -f1) % 1000))"
fi

monoquad_build() {
  bash "$MONOQUAD_ROOT/scripts/install_deps.sh"
  mkdir -p "$WS/src"
  ln -sfn "$MONOQUAD_ROOT" "$WS/src/monoquad"
  # Always given: the module list and the sanitizers are CMake cache entries, and an earlier
  # subset or sanitizer build must not stick to the next one.
  local modules_arg=(-DMONOQUAD_MODULES="${MONOQUAD_MODULES:-all}" -DMONOQUAD_SANITIZE="${MONOQUAD_SANITIZE:-}")
  local log="$MONOQUAD_BUILD_DIR/build.log"
  echo "monoquad: building in $WS (log: $log)"
  if ! (cd "$WS" && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
          -DCATKIN_ENABLE_TESTING=ON "${modules_arg[@]}" -j"${MONOQUAD_JOBS:-2}" "$@") >"$log" 2>&1; then
    grep -E "error|Error" "$log" | head -40 >&2
    tail -20 "$log" >&2
    echo "monoquad: build failed" >&2
    return 1
  fi
  set +u
  # shellcheck disable=SC1091
  source "$WS/devel/setup.bash"
  set -u
}
