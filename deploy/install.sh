#!/usr/bin/env bash
# Installs birdseye on a site machine (a Pi zone node or the aggregator host) from its Debian
# packages, with apt resolving their Depends:
#   deploy/install.sh [--debs DIR] [node] [aggregator] [viewer] [tools]    (default: node)
# Without --debs it first builds the packages for this machine's architecture
# (deploy/build-packages.sh --arch $(dpkg --print-architecture) --out out/debs). Then see
# docs/install.md: put the site files in /etc/birdseye/site/, one /etc/birdseye/node-<zone>.env
# per camera, and systemctl enable --now birdseye-node@<zone> (or birdseye-aggregator).
set -euo pipefail
cd "$(dirname "$0")/.."
debs=""
packages=()
while [ $# -gt 0 ]; do
  case "$1" in
    --debs) debs=${2:?--debs needs a folder}; shift 2 ;;
    node|aggregator|viewer|tools) packages+=("$1"); shift ;;
    *) echo "install: error: unknown argument '$1' (expected --debs DIR, node, aggregator, viewer, tools)" >&2; exit 2 ;;
  esac
done
[ ${#packages[@]} -gt 0 ] || packages=(node)
arch=$(dpkg --print-architecture)
if [ -z "$debs" ]; then
  debs=out/debs
  bash deploy/build-packages.sh --arch "$arch" --out "$debs"
fi
files=()
for p in "${packages[@]}"; do
  f=$(ls "$debs"/birdseye-"$p"_*_"$arch".deb 2>/dev/null | sort -V | tail -1)
  [ -n "$f" ] || { echo "install: error: no birdseye-${p}_*_$arch.deb in $debs" >&2; exit 1; }
  files+=("$(cd "$(dirname "$f")" && pwd)/$(basename "$f")")
done
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get install -y "${files[@]}"
echo "installed ${packages[*]}; next: docs/install.md (site files in /etc/birdseye/site/, then systemctl enable --now birdseye-node@ZONE or birdseye-aggregator)"
