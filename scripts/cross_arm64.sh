#!/usr/bin/env bash
# Cross-builds the core libraries (no ROS) and their gtests for arm64, the Odroid-class onboard
# computer, and runs every gtest binary under qemu-user. From a fresh Debian 12 machine:
#   1. installs the cross toolchain and qemu-user on the host (apt-get, simulated first: a plan
#      that would remove a package stops the script);
#   2. lays out an arm64 sysroot, build/arm64/sysroot, from Debian's arm64 packages of the core
#      libraries' dependencies: a private apt state (arm64 only, empty dpkg status, in
#      build/arm64/apt) resolves and downloads them, dpkg-deb -x unpacks them. The host's own
#      package state is never touched (multiarch libfoo-dev:arm64 would replace the host's
#      libfoo-dev, and with it the ROS build);
#   3. configures the top-level CMakeLists with MONOQUAD_CORE_ONLY=ON and
#      cmake/toolchain-aarch64.cmake into build/arm64/build, builds the test binaries;
#   4. runs each under qemu-aarch64 -L build/arm64/sysroot (logs in build/arm64/logs) and ends
#      with "N passed, N failed" (gtest test cases; a binary that dies counts as one failure).
# Environment: MONOQUAD_JOBS (compile jobs, default 1), MONOQUAD_ARM64_DIR (default build/arm64),
# MONOQUAD_MODULES (default all). Re-runs reuse the sysroot while the package set is unchanged.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
OUT=${MONOQUAD_ARM64_DIR:-$ROOT/build/arm64}
JOBS=${MONOQUAD_JOBS:-1}
MODULES=${MONOQUAD_MODULES:-all}
SYSROOT=$OUT/sysroot
APTDIR=$OUT/apt
BUILD=$OUT/build
LOGS=$OUT/logs
TRIPLET=aarch64-linux-gnu

HOST_PACKAGES=(crossbuild-essential-arm64 g++-aarch64-linux-gnu qemu-user cmake make python3)
# What the core libraries and their tests link (CMakeLists.txt, src/*/CMakeLists.txt,
# sim/CMakeLists.txt): Debian's OpenCVConfig.cmake checks every OpenCV module's files, so the
# whole libopencv-dev; the C and C++ development files the cross compiler links against.
ARM64_PACKAGES=(libc6-dev libstdc++-12-dev libeigen3-dev libopencv-dev libbullet-dev
  liburdfdom-dev libyaml-cpp-dev libgtest-dev)

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
mkdir -p "$OUT" "$LOGS"
log() { echo "cross_arm64: $*"; }
t_start=$(date +%s)

# 1. Host tools.
$SUDO apt-get update -qq
plan=$(apt-get -s install "${HOST_PACKAGES[@]}")
if grep -q '^Remv' <<<"$plan"; then
  grep '^Remv' <<<"$plan" >&2
  log "installing ${HOST_PACKAGES[*]} would remove the packages above: stopping" >&2
  exit 1
fi
if grep -q '^Inst' <<<"$plan"; then
  log "installing host tools: ${HOST_PACKAGES[*]}"
  $SUDO apt-get install -y -qq --no-remove "${HOST_PACKAGES[@]}" >"$LOGS/apt_host.log" 2>&1 || {
    tail -20 "$LOGS/apt_host.log" >&2; exit 1; }
fi

# 2. The arm64 sysroot. APT_CONFIG adds to the host's configuration (sources, proxies): only
# the architecture, the state and the cache are the private ones.
mkdir -p "$APTDIR/lists/partial" "$APTDIR/cache/archives/partial"
touch "$APTDIR/status"
cat >"$APTDIR/apt.conf" <<EOF
APT::Architecture "arm64";
APT::Architectures { "arm64"; };
APT::Install-Recommends "false";
Dir::State "$APTDIR";
Dir::State::Lists "$APTDIR/lists";
Dir::State::status "$APTDIR/status";
Dir::Cache "$APTDIR/cache";
EOF
export APT_CONFIG=$APTDIR/apt.conf
apt-get update -qq
apt-get install -y -qq --download-only "${ARM64_PACKAGES[@]}" >"$LOGS/apt_arm64.log" 2>&1 || {
  tail -20 "$LOGS/apt_arm64.log" >&2; exit 1; }
unset APT_CONFIG
# The package set of this run: the archive keeps older versions too, so ask apt for the current
# closure (the file names of the versions it would install into an empty arm64 root).
debs=$(APT_CONFIG=$APTDIR/apt.conf apt-get install -s -qq "${ARM64_PACKAGES[@]}" |
  sed -n 's/^Inst \([^ ]*\) (\([^ ]*\) .*/\1_\2/p' | sed 's/:/%3a/' | sort)
stamp=$(sha256sum <<<"$debs" | cut -c1-16)
if [ "$(cat "$SYSROOT/.monoquad_stamp" 2>/dev/null)" != "$stamp" ]; then
  log "unpacking $(wc -l <<<"$debs") arm64 packages into $SYSROOT"
  rm -rf "$SYSROOT"
  mkdir -p "$SYSROOT"
  for d in $debs; do
    dpkg-deb -x "$(ls "$APTDIR"/cache/archives/"${d}"_*.deb | head -1)" "$SYSROOT"
  done
  # Absolute symlinks (libz.so -> /lib/...) would point into the host: make them relative.
  find "$SYSROOT" -type l -lname '/*' -print0 | while IFS= read -r -d '' l; do
    ln -sfn "$(realpath -m --relative-to="$(dirname "$l")" "$SYSROOT$(readlink "$l")")" "$l"
  done
  # The links update-alternatives would make at install time (OpenCV links BLAS and LAPACK).
  ln -sfn blas/libblas.so.3 "$SYSROOT/usr/lib/$TRIPLET/libblas.so.3"
  ln -sfn lapack/liblapack.so.3 "$SYSROOT/usr/lib/$TRIPLET/liblapack.so.3"
  echo "$stamp" >"$SYSROOT/.monoquad_stamp"
fi
t_sysroot=$(date +%s)

# 3. Configure and build the core libraries and their gtests.
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_TOOLCHAIN_FILE="$ROOT/cmake/toolchain-aarch64.cmake" \
  -DMONOQUAD_ARM64_SYSROOT="$SYSROOT" -DMONOQUAD_CORE_ONLY=ON -DMONOQUAD_MODULES="$MODULES" \
  >"$LOGS/configure.log" 2>&1 || { tail -30 "$LOGS/configure.log" >&2; exit 1; }
tests=$(cd "$BUILD" && ctest -N | sed -n 's/^ *Test *#[0-9]*: //p')
[ -n "$tests" ] || { log "no gtest binary configured" >&2; exit 1; }
log "building $(echo $tests) with $JOBS job(s)"
# shellcheck disable=SC2086
cmake --build "$BUILD" -j"$JOBS" --target $tests >"$LOGS/build.log" 2>&1 || {
  grep -B2 -A8 -m5 'error' "$LOGS/build.log" >&2 || tail -30 "$LOGS/build.log" >&2; exit 1; }
t_build=$(date +%s)

# 4. Run every gtest binary under qemu-user.
passed=0
failed=0
for t in $tests; do
  bin=$(find "$BUILD" -name "$t" -type f -perm -u+x | head -1)
  set +e
  qemu-aarch64 -L "$SYSROOT" "$bin" --gtest_color=no >"$LOGS/$t.log" 2>&1
  rc=$?
  set -e
  ok=$(grep -c '^\[       OK \] ' "$LOGS/$t.log" || true)
  bad=$(grep -cE '^\[  FAILED  \] .* \([0-9]+ ms\)$' "$LOGS/$t.log" || true)
  if [ "$rc" -ne 0 ] && [ "$bad" -eq 0 ]; then
    bad=1  # died before gtest could report a failure
  fi
  log "$t: $ok passed, $bad failed (exit $rc, log $LOGS/$t.log)"
  passed=$((passed + ok))
  failed=$((failed + bad))
done
t_end=$(date +%s)
log "sysroot $((t_sysroot - t_start)) s, build $((t_build - t_sysroot)) s, tests under qemu $((t_end - t_build)) s"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
