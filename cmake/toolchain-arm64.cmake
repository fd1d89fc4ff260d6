# Cross toolchain: Debian 12 arm64 (Raspberry Pi OS bookworm 64-bit) from an amd64 Debian 12
# machine. Compilers from crossbuild-essential-arm64, headers and libraries from a Debian 12 arm64
# sysroot (deploy/build-packages.sh makes one with mmdebstrap), protoc from the build machine
# (protobuf-compiler; bookworm's amd64 protoc and arm64 libprotobuf are the same version).
#   cmake -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-arm64.cmake -DBIRDSEYE_SYSROOT=/path/to/sysroot
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# The sysroot: a cache variable (or the BIRDSEYE_SYSROOT environment variable) so that
# try_compile's nested projects see it too.
if(NOT BIRDSEYE_SYSROOT AND DEFINED ENV{BIRDSEYE_SYSROOT})
  set(BIRDSEYE_SYSROOT "$ENV{BIRDSEYE_SYSROOT}")
endif()
if(NOT BIRDSEYE_SYSROOT OR NOT EXISTS "${BIRDSEYE_SYSROOT}/usr/include")
  message(FATAL_ERROR "toolchain-arm64: BIRDSEYE_SYSROOT='${BIRDSEYE_SYSROOT}' is not a Debian arm64 "
    "sysroot (expected usr/include in it); deploy/build-packages.sh --arch arm64 makes one")
endif()
set(BIRDSEYE_SYSROOT "${BIRDSEYE_SYSROOT}" CACHE PATH "Debian 12 arm64 sysroot")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES BIRDSEYE_SYSROOT)
set(ENV{BIRDSEYE_SYSROOT} "${BIRDSEYE_SYSROOT}")

set(CMAKE_SYSROOT "${BIRDSEYE_SYSROOT}")
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Libraries, headers and CMake packages only from the sysroot; programs (protoc) from the host.
set(CMAKE_FIND_ROOT_PATH "${BIRDSEYE_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(Protobuf_PROTOC_EXECUTABLE /usr/bin/protoc CACHE FILEPATH "host protoc")

# pkg-config (FindPkgConfig) reads the sysroot's .pc files and prefixes their paths with it.
set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_LIBDIR}
  "${BIRDSEYE_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${BIRDSEYE_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${BIRDSEYE_SYSROOT}")

# Run arm64 test programs (ctest, gtest_discover_tests) through qemu with the sysroot's loader.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L "${BIRDSEYE_SYSROOT}")

# The packages are arm64 whatever the build machine is (cmake/install.cmake).
set(BIRDSEYE_DEB_ARCHITECTURE arm64 CACHE STRING "Debian architecture of the packages")
