#!/usr/bin/env bash
# Installs the Debian 12 packages monoquad needs (ROS 1 comes from Debian's own archive).
# Idempotent and quiet when nothing is missing. rosdep needs the internet, so the list is here.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  ros-core-dev catkin python3-catkin-pkg python3-rospkg python3-empy
  libroscpp-dev librosbag-dev python3-rosbag python3-rostest librostest-dev
  python3-rosgraph python3-rosgraph-msgs libros-rosgraph-msgs-dev
  libstd-msgs-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libstd-srvs-dev libvisualization-msgs-dev libdiagnostic-updater-dev
  ros-message-generation ros-message-runtime
  libtf2-ros-dev libtf2-eigen-dev libtf2-geometry-msgs-dev
  libcv-bridge-dev libimage-transport-dev
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  liburdf-dev liburdfdom-dev ros-robot-state-publisher
  libeigen3-dev libopencv-dev libceres-dev libbullet-dev
  libgtest-dev googletest
  python3-numpy python3-yaml python3-venv python3-matplotlib
  libyaml-cpp-dev rosbash topic-tools python3-tf2-ros tf2-tools python3-sensor-msgs python3-nav-msgs python3-geometry-msgs
  python3-visualization-msgs
  rviz xvfb xauth imagemagick
  python3-std-srvs  # std_srvs/Trigger (/vo/reset, /fusion/reset) from rostest scripts
  python3-skimage  # ships skimage/data/gravel.png, the ground of config/worlds/gravel.yaml
  libnodeletlib-dev libnodeletlib-tools python3-nodelet  # the onboard nodes as nodelets in one manager
  python3-diagnostic-msgs  # /diagnostics in rostest scripts (test/integration/malformed_input.test)
)
# Groups a tool asks for on top (not needed by the main job or the test command):
#   fuzz: libFuzzer and the sanitizer runtimes of scripts/fuzz.sh
for group in "$@"; do
  case "$group" in
    fuzz) PACKAGES+=(clang-14 libclang-rt-14-dev) ;;
    *) echo "install_deps: unknown group '$group' (known: fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install_deps: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/monoquad_apt.log 2>&1 || {
  echo "install_deps: apt-get failed, see /tmp/monoquad_apt.log" >&2; tail -20 /tmp/monoquad_apt.log >&2; exit 1; }
