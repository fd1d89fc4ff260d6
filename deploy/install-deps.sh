#!/usr/bin/env bash
# Installs the Debian 12 packages birdseye builds and tests with. Idempotent: asks apt only for
# what is missing. Runs as root, or through sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libapriltag-dev libopencv-dev libopencv-contrib-dev libeigen3-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler libcivetweb-dev
  libzstd-dev liblz4-dev
  libimgui-dev libglfw3-dev libgl-dev
  libgtest-dev libbenchmark-dev
  libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev gstreamer1.0-plugins-base gstreamer1.0-plugins-good
  xvfb xauth libgl1-mesa-dri
  nodejs
  dpkg-dev file systemd libsystemd-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm installs the tests' reference readers (tests/js); any npm will do.
command -v npm >/dev/null || missing+=(npm)
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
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
