#!/usr/bin/env bash
# Builds birdseye's four Debian packages (birdseye-node, -aggregator, -viewer, -tools) for the
# Debian 12 architecture given, on an amd64 Debian 12 machine:
#   deploy/build-packages.sh --arch amd64|arm64 --out DIR [--jobs N] [--build-dir DIR]
#                            [--sysroot DIR] [--skip-checks]
# Installs what it needs from Debian (apt-get), configures a release build of every role with
# tests off (CMAKE_INSTALL_PREFIX=/usr), builds, runs cpack and writes
# birdseye-<package>_<version>_<arch>.deb into DIR. Then checks the node package's Depends (no
# GUI, no test, no Node.js package). For arm64 the build is a cross build (crossbuild-essential-
# arm64, cmake/toolchain-arm64.cmake) against a Debian 12 arm64 sysroot made by mmdebstrap and
# cached in ~/.cache/birdseye/sysroot-arm64 (remade when its package list changes); then the
# node's unit tests and `birdseye-node --version` run under qemu-aarch64-static, the node runs
# on a root holding only its package's Depends, and its poses on rendered frames are compared
# with the amd64 node's (--skip-checks skips these). Builds take /tmp/birdseye-build.lock (the
# machine is shared) and run with -j2 unless --jobs says otherwise.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
prog=build-packages

arch=""
out=""
jobs=2
build_dir=""
sysroot=""
checks=1
usage() { echo "usage: deploy/build-packages.sh --arch amd64|arm64 --out DIR [--jobs N] [--build-dir DIR] [--sysroot DIR] [--skip-checks]" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) arch=${2:-}; shift 2 ;;
    --out) out=${2:-}; shift 2 ;;
    --jobs) jobs=${2:-}; shift 2 ;;
    --build-dir) build_dir=${2:-}; shift 2 ;;
    --sysroot) sysroot=${2:-}; shift 2 ;;
    --skip-checks) checks=0; shift ;;
    -h|--help) usage ;;
    *) echo "$prog: error: unknown argument '$1'" >&2; usage ;;
  esac
done
case "$arch" in amd64|arm64) ;; *) echo "$prog: error: --arch must be amd64 or arm64 (got '$arch')" >&2; exit 2 ;; esac
[ -n "$out" ] || { echo "$prog: error: --out DIR is required" >&2; exit 2; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "$prog: error: --jobs must be a positive integer (got '$jobs')" >&2; exit 2; }
host_arch=$(dpkg --print-architecture)
# arm64 on amd64 is a cross build; the machine's own architecture (amd64, or arm64 on a Pi) a
# native one.
cross=0
if [ "$arch" != "$host_arch" ]; then
  [ "$host_arch" = amd64 ] && [ "$arch" = arm64 ] ||
    { echo "$prog: error: --arch $arch on a $host_arch machine: only amd64 cross-builds (to arm64)" >&2; exit 1; }
  cross=1
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)
build_dir=${build_dir:-$repo/build/packages-$arch}
lock=/tmp/birdseye-build.lock
step() { echo "== $prog: $* ($(date -u +%H:%M:%S))"; }
started=$(date +%s)

# ---- Debian packages of the build machine
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
apt_install() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  step "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}
# The amd64 build needs the whole tree's -dev packages (install-deps.sh); cpack needs dpkg-dev
# (dpkg-shlibdeps) and file; the checks need python3 and systemd (systemd-analyze).
bash "$repo/deploy/install-deps.sh"
apt_install dpkg-dev file python3 systemd ccache
if [ "$cross" = 1 ]; then
  apt_install crossbuild-essential-arm64 mmdebstrap qemu-user-static protobuf-compiler
fi

# ---- arm64 sysroot: the -dev packages of every role, gtest for the node's unit tests and the
# GStreamer plugins their gst: pipelines run through (multifilesrc, pngdec, videoconvert, ...)
sysroot_packages=(
  libc6-dev libstdc++-12-dev
  libapriltag-dev libopencv-dev libopencv-contrib-dev libeigen3-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libzmq3-dev cppzmq-dev libprotobuf-dev
  libimgui-dev libglfw3-dev libgl-dev libgtest-dev
  libsystemd-dev libcivetweb-dev libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev
  libzstd-dev liblz4-dev
  gstreamer1.0-plugins-base gstreamer1.0-plugins-good
)
# link_alternatives DIR: the default BLAS/LAPACK (reference implementation) linked where
# update-alternatives would put them.
link_alternatives() {
  local libdir=$1/usr/lib/aarch64-linux-gnu d f
  for d in blas lapack; do
    for f in "$libdir/$d"/lib*.so*; do
      [ -e "$f" ] && [ ! -e "$libdir/$(basename "$f")" ] && ln -s "$d/$(basename "$f")" "$libdir/$(basename "$f")"
    done
  done
  return 0
}
# make_root DIR PACKAGE...: a Debian 12 arm64 tree with the packages and their dependencies
# unpacked (not configured), absolute symlinks made relative so that they resolve inside DIR,
# and DIR/shlibs.local: the shlibs control lines of every package in it, for dpkg-shlibdeps.
# Reused when DIR/.packages lists the same packages.
make_root() {
  local dir=$1; shift
  local want
  want=$(printf '%s\n' "$@" | sort -u)
  if [ -f "$dir/.packages" ] && [ "$(cat "$dir/.packages")" = "$want" ]; then
    echo "$prog: reusing $dir"
    link_alternatives "$dir"
    return 0
  fi
  step "making $dir (mmdebstrap, ${#@} packages)"
  rm -rf "$dir.tmp"
  mmdebstrap --quiet --variant=extract --arch=arm64 --skip=cleanup/apt/cache \
    --include="$(IFS=,; echo "$*")" bookworm "$dir.tmp"
  local deb
  : > "$dir.tmp/shlibs.local"
  for deb in "$dir.tmp"/var/cache/apt/archives/*.deb; do
    dpkg-deb --info "$deb" shlibs 2>/dev/null | grep -v '^udeb:' >> "$dir.tmp/shlibs.local" || true
  done
  rm -f "$dir.tmp"/var/cache/apt/archives/*.deb
  local link target
  while IFS= read -r -d '' link; do
    target=$(readlink "$link")
    ln -sfn "$(realpath -m --relative-to="$(dirname "$link")" "$dir.tmp$target")" "$link"
  done < <(find "$dir.tmp" -type l -lname '/*' -print0)
  # Links that maintainer scripts would make (not run here): update-alternatives' libblas.so.3
  # and liblapack.so.3, which libarmadillo (under OpenCV's GDAL) needs at link and run time.
  link_alternatives "$dir.tmp"
  echo "$want" > "$dir.tmp/.packages"
  rm -rf "$dir"
  mv "$dir.tmp" "$dir"
}

cmake_args=(
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr
  -DBIRDSEYE_BUILD_TESTS=OFF -DBIRDSEYE_BUILD_BENCHMARKS=OFF
  -DBIRDSEYE_BUILD_NODE=ON -DBIRDSEYE_BUILD_AGGREGATOR=ON -DBIRDSEYE_BUILD_VIEWER=ON
  -DBIRDSEYE_BUILD_TOOLS=ON -DBIRDSEYE_PLUGIN_SEARCH_BUILD_TREE=OFF
  -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache
)
cpack_env=()
if [ "$cross" = 1 ]; then
  sysroot=${sysroot:-$HOME/.cache/birdseye/sysroot-arm64}
  make_root "$sysroot" "${sysroot_packages[@]}"
  cmake_args+=(-DCMAKE_TOOLCHAIN_FILE="$repo/cmake/toolchain-arm64.cmake" -DBIRDSEYE_SYSROOT="$sysroot")
  # dpkg-shlibdeps of the build machine knows only its own installed packages: a wrapper on PATH
  # (CPack finds dpkg-shlibdeps there) makes it look for libraries in the sysroot (-l) and take
  # their package and version from the sysroot's shlibs control lines (-L).
  wrapper_dir="$build_dir/shlibdeps-wrapper"
  mkdir -p "$wrapper_dir"
  cat > "$wrapper_dir/dpkg-shlibdeps" <<EOF
#!/bin/sh
exec /usr/bin/dpkg-shlibdeps -L"$sysroot/shlibs.local" -l"$sysroot/usr/lib/aarch64-linux-gnu" -l"$sysroot/lib/aarch64-linux-gnu" "\$@"
EOF
  chmod 755 "$wrapper_dir/dpkg-shlibdeps"
  cpack_env=(env PATH="$wrapper_dir:$PATH")
fi

# ---- configure, build, package (one lock for all of it: the machine is shared)
step "configure and build $arch in $build_dir (-j$jobs)"
flock "$lock" bash -c '
  set -e
  cmake -S "$1" -B "$2" "${@:4}" > "$2.configure.log" || { cat "$2.configure.log"; exit 1; }
  cmake --build "$2" -j"$3"' build "$repo" "$build_dir" "$jobs" "${cmake_args[@]}"
step "cpack"
rm -f "$build_dir"/birdseye-*.deb
(cd "$build_dir" && flock "$lock" "${cpack_env[@]}" cpack -G DEB > cpack.log 2>&1) || { cat "$build_dir/cpack.log"; exit 1; }
version=$(sed -n 's/^BIRDSEYE_DEB_VERSION:INTERNAL=//p' "$build_dir/CMakeCache.txt")
debs=()
for p in node aggregator viewer tools; do
  f="$build_dir/birdseye-${p}_${version}_${arch}.deb"
  [ -f "$f" ] || { echo "$prog: error: cpack wrote no $(basename "$f")" >&2; ls "$build_dir"/*.deb >&2 || true; exit 1; }
  cp "$f" "$out/"
  debs+=("$out/$(basename "$f")")
done

# ---- the node package depends on no GUI, test or Node.js package
node_deb="$out/birdseye-node_${version}_${arch}.deb"
node_depends=$(dpkg-deb -f "$node_deb" Depends)
echo "$prog: birdseye-node Depends: $node_depends"
bash "$repo/deploy/check-node-depends.sh" "$node_deb"
for f in "${debs[@]}"; do
  echo "$prog: $(basename "$f") $(du -k "$f" | cut -f1) KiB, Depends: $(dpkg-deb -f "$f" Depends | cut -c1-150)"
done

if [ "$cross" = 1 ] && [ "$checks" = 1 ]; then
  qemu=(qemu-aarch64-static -L "$sysroot")
  # ---- the node's unit tests, built for arm64 in the same tree, run under qemu (ctest runs
  # them through CMAKE_CROSSCOMPILING_EMULATOR)
  step "node unit tests for arm64"
  flock "$lock" bash -c '
    set -e
    cmake -B "$1" -DBIRDSEYE_BUILD_TESTS=ON > /dev/null
    targets=$(cd "$1" && ctest -N -R "^node/" | sed -n "s|.*Test *#[0-9]*: node/|node_|p")
    [ -n "$targets" ] || { echo "no node tests"; exit 1; }
    args=(); for t in $targets; do args+=(--target "$t"); done
    cmake --build "$1" -j"$2" "${args[@]}"
    cd "$3" && ctest --test-dir "$1" -R "^node/" --output-on-failure' tests "$build_dir" "$jobs" "$repo"
  # ---- --version (--help before that flag exists) under qemu with the whole sysroot
  step "birdseye-node --version under qemu"
  node_bin="$build_dir/node/birdseye-node"
  "${qemu[@]}" "$node_bin" --version || "${qemu[@]}" "$node_bin" --help | head -3
  # ---- the node package's Depends alone are enough to run it: a root with only those
  step "birdseye-node in a root of only its Depends"
  runroot="$HOME/.cache/birdseye/noderoot-arm64"
  qemu_runroot=(qemu-aarch64-static -L "$runroot")
  dep_names=$(echo "$node_depends" | tr ',' '\n' | sed 's/|.*//; s/^ *//; s/[ (].*//' | grep -v '^$')
  # shellcheck disable=SC2086
  make_root "$runroot" $dep_names
  rm -rf "$runroot/pkg" && mkdir -p "$runroot/pkg"
  dpkg-deb -x "$node_deb" "$runroot/pkg"
  cp -a "$runroot/pkg/usr/bin/birdseye-node" "$runroot/usr/bin/"
  if "${qemu_runroot[@]}" "$runroot/usr/bin/birdseye-node" --version; then :; else
    "${qemu_runroot[@]}" "$runroot/usr/bin/birdseye-node" --help | head -3
  fi
  # ---- the same poses as the amd64 node on the same rendered frames
  step "arm64 node against the amd64 node on rendered frames"
  amd64_build="$repo/build/packages-amd64"
  [ -x "$amd64_build/node/birdseye-node" ] || amd64_build="$repo/build"
  if [ -x "$amd64_build/node/birdseye-node" ] && [ -x "$amd64_build/sim/birdseye-sim" ]; then
    frames=$(mktemp -d)
    flock "$lock" "$amd64_build/sim/birdseye-sim" zone --out "$frames/zone" --frames 20 --views 2 --supersample 2 > /dev/null
    for a in amd64 arm64; do
      runner=()
      bin="$amd64_build/node/birdseye-node"
      [ "$a" = arm64 ] && runner=("${qemu_runroot[@]}") && bin="$runroot/usr/bin/birdseye-node"
      flock "$lock" "${runner[@]}" "$bin" --zone "$frames/zone/truth/zone.yaml" --field "$frames/zone/field.yaml" \
        --source "images:$frames/zone/frames" --output "jsonl:$frames/$a.jsonl" --log-level warn
    done
    python3 "$repo/deploy/compare-poses.py" "$frames/amd64.jsonl" "$frames/arm64.jsonl"
    rm -rf "$frames"
  else
    echo "$prog: no amd64 build (build/packages-amd64/ or build/) with birdseye-node and birdseye-sim: pose comparison skipped"
  fi
fi
step "done in $(( $(date +%s) - started )) s: ${debs[*]}"
