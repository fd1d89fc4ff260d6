#!/usr/bin/env bash
# check-node-depends.sh birdseye-node_VERSION_ARCH.deb: fails (exit 1, naming them) when the node
# package depends on a GUI (GLFW, GL, X, ImGui), test (GoogleTest, Benchmark) or Node.js package,
# or does not recommend the Pi camera's GStreamer plugin. Used by build-packages.sh and
# tests/packaging/package_test.sh.
set -euo pipefail
deb=${1:?usage: check-node-depends.sh NODE.deb}
bad=$(dpkg-deb -f "$deb" Depends | tr ',|' '\n\n' | sed 's/^ *//; s/[ (:].*//' |
  grep -E '^(libglfw|libgl1|libglx|libglu|libgles|libopengl|libegl|libimgui|libx11|libxcb|libgtk|libqt|libgtest|libgmock|libbenchmark|googletest|nodejs|libnode)' || true)
if [ -n "$bad" ]; then
  echo "check-node-depends: $(basename "$deb") depends on GUI/test/Node.js packages: $(echo $bad)" >&2
  exit 1
fi
if ! dpkg-deb -f "$deb" Recommends | grep -q 'gstreamer1.0-libcamera'; then
  echo "check-node-depends: $(basename "$deb") does not recommend gstreamer1.0-libcamera" >&2
  exit 1
fi
