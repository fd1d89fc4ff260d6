#!/usr/bin/env bash
# Installs birdseye on a site machine (a Pi zone node or the aggregator host): packages, a
# release build, the binaries to /usr/local/bin and the systemd unit. Run from the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake -S . -B build-release -DCMAKE_BUILD_TYPE=Release -DBIRDSEYE_BUILD_TESTS=OFF -DBIRDSEYE_BUILD_BENCHMARKS=OFF
cmake --build build-release -j"$(nproc)"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
"${sudo_cmd[@]}" install -m 755 build-release/node/birdseye-node build-release/calib/birdseye-calib \
  build-release/sim/birdseye-sim build-release/aggregator/birdseye-aggregator build-release/logtool/birdseye-log \
  build-release/demo/birdseye-demo /usr/local/bin/
"${sudo_cmd[@]}" install -d /etc/birdseye
"${sudo_cmd[@]}" install -m 644 deploy/systemd/birdseye-node@.service deploy/systemd/birdseye-aggregator.service \
  /etc/systemd/system/
echo "installed; put field.yaml, zoneN.yaml and zoneN.env in /etc/birdseye, then: systemctl enable --now birdseye-node@zoneN"
