#!/usr/bin/env bash
# Installs the Debian 12 packages birdseye builds and tests with. Idempotent: asks apt only for
# what is missing. Runs as root, or through sudo when not root.
#
#   deploy/install-deps.sh [--role ROLE[,ROLE...]] [--list]
#
# ROLE is one of the CMake build roles (CMakeLists.txt, BIRDSEYE_BUILD_*):
#   node        birdseye-node on a Pi: the core libraries, GStreamer, GoogleTest (its unit tests)
#   aggregator  birdseye-aggregator, -log, -eval, -belief: + civetweb, Node.js/npm (the MCAP reader tests)
#   viewer      birdseye-viewer: + Dear ImGui, GLFW, OpenGL, Xvfb (its tests)
#   tools       birdseye-calib, -sim, -plan: + OpenCV contrib (aruco); the demo also needs node,aggregator
#   fuzz        the libFuzzer targets (tests/fuzz/run.sh): clang 14 and its libFuzzer
#   all         every role, Google Benchmark, the packaging tools, iproute2 (the network fault
#               test's ip and tc); the default, what CI and quickstart.sh use
# --list prints the packages of the roles, one a line, and installs nothing.
#
# Debian's libopencv-dev (the only package with OpenCVConfig.cmake) itself depends on
# libopencv-contrib-dev, so apt still brings that in for every role; the lists name what the
# build looks up. The per-module -dev packages (libopencv-core-dev, ...) cannot stand in for it:
# they hold headers and static archives only, no libopencv_*.so links and no CMake or pkg-config
# files (docs/install.md).
set -euo pipefail

core=(
  build-essential cmake pkg-config
  libapriltag-dev libopencv-dev libeigen3-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler
  libzstd-dev liblz4-dev libsystemd-dev
  libgtest-dev
)
node=(libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev gstreamer1.0-plugins-base gstreamer1.0-plugins-good)
aggregator=(libcivetweb-dev nodejs)
viewer=(libimgui-dev libglfw3-dev libgl-dev xvfb xauth libgl1-mesa-dri)
tools=(libopencv-contrib-dev)
fuzz=(clang-14 libfuzzer-14-dev)
extras=(libbenchmark-dev dpkg-dev file systemd iproute2)

roles="all"
list=0
while [ $# -gt 0 ]; do
  case "$1" in
    --role) [ $# -ge 2 ] || { echo "install-deps: error: --role: expected node, aggregator, viewer, tools, fuzz or all" >&2; exit 2; }
            roles="$2"; shift 2 ;;
    --role=*) roles="${1#--role=}"; shift ;;
    --list) list=1; shift ;;
    -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "install-deps: error: unknown argument '$1' (expected --role ROLE[,ROLE...] or --list)" >&2; exit 2 ;;
  esac
done

packages=("${core[@]}")
needs_npm=0
IFS=',' read -r -a wanted <<< "$roles"
[ ${#wanted[@]} -gt 0 ] || { echo "install-deps: error: --role: expected node, aggregator, viewer, tools, fuzz or all, got ''" >&2; exit 2; }
for role in "${wanted[@]}"; do
  case "$role" in
    node) packages+=("${node[@]}") ;;
    aggregator) packages+=("${aggregator[@]}"); needs_npm=1 ;;
    viewer) packages+=("${viewer[@]}") ;;
    tools) packages+=("${tools[@]}") ;;
    fuzz) packages+=("${fuzz[@]}") ;;
    all) packages+=("${node[@]}" "${aggregator[@]}" "${viewer[@]}" "${tools[@]}" "${fuzz[@]}" "${extras[@]}"); needs_npm=1 ;;
    *) echo "install-deps: error: --role: expected node, aggregator, viewer, tools, fuzz or all, got '$role'" >&2; exit 2 ;;
  esac
done
# Each package once, in the order first named.
declare -A seen=()
unique=()
for p in "${packages[@]}"; do
  [ -n "${seen[$p]:-}" ] && continue
  seen[$p]=1
  unique+=("$p")
done
packages=("${unique[@]}")

if [ "$list" -eq 1 ]; then
  printf '%s\n' "${packages[@]}"
  [ "$needs_npm" -eq 0 ] || echo npm
  exit 0
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm installs the tests' reference readers (tests/js); any npm will do.
[ "$needs_npm" -eq 0 ] || command -v npm >/dev/null || missing+=(npm)
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages of role $roles present"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
