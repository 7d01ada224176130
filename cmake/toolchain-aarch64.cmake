# Cross-compiling the core libraries for arm64 (Odroid-class boards) with Debian's cross
# toolchain (g++-aarch64-linux-gnu) against a sysroot of Debian arm64 packages, as
# scripts/cross_arm64.sh lays it out: build/arm64/sysroot unless -DMONOQUAD_ARM64_SYSROOT=DIR.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

set(MONOQUAD_ARM64_SYSROOT ${CMAKE_CURRENT_LIST_DIR}/../build/arm64/sysroot
  CACHE PATH "arm64 sysroot (Debian arm64 packages unpacked)")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES MONOQUAD_ARM64_SYSROOT)
get_filename_component(CMAKE_SYSROOT ${MONOQUAD_ARM64_SYSROOT} ABSOLUTE)
if(NOT EXISTS ${CMAKE_SYSROOT}/usr/lib/aarch64-linux-gnu)
  message(FATAL_ERROR "no arm64 sysroot at ${CMAKE_SYSROOT}: scripts/cross_arm64.sh makes it")
endif()

# GCC notes on arm64 that passing some structs by value changed ABI in GCC 10.1: everything here
# is built by one GCC 12, so the note says nothing and would bury real warnings.
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi")

# Libraries, headers and CMake packages come from the sysroot only; programs run during the
# build (python3 for scripts/check_layering.py) from the host.
set(CMAKE_FIND_ROOT_PATH ${CMAKE_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# ctest runs the arm64 test binaries through qemu-user with the sysroot's loader and libraries.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L ${CMAKE_SYSROOT})
