#!/usr/bin/env bash
# packaging/package_test BUILD_DIR: builds the Debian packages from the build tree (cpack), unpacks
# them into a scratch root (dpkg -x) and checks that every file is where the units, the example
# env files and docs/install.md say: the programs the units start, the units (systemd-analyze
# verify from that root, failing on any warning about them), /etc/birdseye's conffiles, the
# proto files, the examples, the maintainer scripts creating the birdseye user, and that the node
# package depends on no GUI, test or Node.js package. Runs from the repository root.
set -euo pipefail
build=${1:?usage: package_test.sh BUILD_DIR}
build=$(cd "$build" && pwd)
repo=$(pwd)
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
failures=0
checks=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
check() { checks=$((checks + 1)); }

version=$(sed -n 's/^BIRDSEYE_DEB_VERSION:INTERNAL=//p' "$build/CMakeCache.txt")
arch=$(dpkg --print-architecture)
# Which programs this build role has, and the package each belongs in (cmake/install.cmake).
declare -A package_of=(
  [birdseye-node]=node
  [birdseye-aggregator]=aggregator [birdseye-log]=aggregator [birdseye-eval]=aggregator
  [birdseye-belief]=aggregator [birdseye-fleet]=aggregator [birdseye-keys]=aggregator
  [birdseye-viewer]=viewer
  [birdseye-calib]=tools [birdseye-sim]=tools [birdseye-plan]=tools [birdseye-demo]=tools
)
declare -A built=()
for program in "${!package_of[@]}"; do
  if [ -n "$(find "$build" -maxdepth 2 -type f -name "$program" -perm -u+x -print -quit)" ]; then
    built[${package_of[$program]}]=1
  fi
done
[ -n "${built[node]:-}" ] && [ -n "${built[aggregator]:-}" ] ||
  { echo "FAIL: the build tree has no birdseye-node or birdseye-aggregator to package"; exit 1; }

# ---- packages from the build tree
(cd "$build" && cpack -G DEB -B "$scratch/debs" > "$scratch/cpack.log" 2>&1) ||
  { cat "$scratch/cpack.log"; echo "FAIL: cpack"; exit 1; }
root=$scratch/root
mkdir -p "$root"
for package in "${!built[@]}"; do
  deb=$scratch/debs/birdseye-${package}_${version}_${arch}.deb
  check
  if [ ! -f "$deb" ]; then
    fail "no $(basename "$deb") (got: $(cd "$scratch/debs" && ls ./*.deb | tr '\n' ' '))"
    continue
  fi
  dpkg -x "$deb" "$root"
  dpkg-deb -c "$deb" | awk '{print $1, $6}' > "$scratch/$package.files"
  mkdir -p "$scratch/control/$package"
  dpkg-deb -e "$deb" "$scratch/control/$package"
  check
  [ "$(dpkg-deb -f "$deb" Package)" = "birdseye-$package" ] || fail "$deb: Package is $(dpkg-deb -f "$deb" Package)"
done

# ---- every built program is in its package, in /usr/bin
for program in "${!package_of[@]}"; do
  package=${package_of[$program]}
  [ -n "${built[$package]:-}" ] || continue
  [ -n "$(find "$build" -maxdepth 2 -type f -name "$program" -perm -u+x -print -quit)" ] || continue
  check
  grep -qx -- "-rwxr-xr-x ./usr/bin/$program" "$scratch/$package.files" ||
    fail "$program is not /usr/bin/$program in birdseye-$package"
done

# ---- the sim: source plugin, where the node looks for it (../lib[/multiarch]/birdseye from /usr/bin)
if [ -n "${built[tools]:-}" ] && [ -f "$build/lib/birdseye/birdseye-source-sim.so" ]; then
  check
  grep -Eq '^-.* \./usr/lib/([a-z0-9_]+-linux-gnu/)?birdseye/birdseye-source-sim\.so$' "$scratch/tools.files" ||
    fail "birdseye-tools has no /usr/lib[/<triplet>]/birdseye/birdseye-source-sim.so"
fi

# ---- the units, the programs they start and the env files they read
units=$root/lib/systemd/system
for unit in birdseye-node@.service birdseye-aggregator.service; do
  check
  [ -f "$units/$unit" ] || { fail "no /lib/systemd/system/$unit"; continue; }
  exec_path=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$units/$unit")
  check
  [ -x "$root$exec_path" ] || fail "$unit starts $exec_path, which is not in the packages"
  for key in User=birdseye Type=notify NotifyAccess=main WatchdogSec=10 ProtectSystem=strict \
      ProtectHome=yes NoNewPrivileges=yes PrivateTmp=yes Restart=on-failure \
      ReadWritePaths=/var/lib/birdseye/recordings; do
    check
    grep -qx "$key" "$units/$unit" || fail "$unit has no $key"
  done
done
check
grep -qx "SupplementaryGroups=video" "$units/birdseye-node@.service" || fail "the node unit has no SupplementaryGroups=video"
grep -qx "EnvironmentFile=/etc/birdseye/node-%i.env" "$units/birdseye-node@.service" ||
  fail "the node unit does not read /etc/birdseye/node-%i.env"
# The env files shipped set every variable their unit's ExecStart uses.
for pair in "birdseye-node@.service:etc/birdseye/node.env.example" \
    "birdseye-aggregator.service:etc/birdseye/aggregator.env"; do
  unit=${pair%%:*} env=${pair#*:}
  check
  [ -f "$root/$env" ] || { fail "no /$env"; continue; }
  for var in $(sed -n 's/^ExecStart=//p' "$units/$unit" | grep -o '\${*BIRDSEYE_[A-Z_]*' | tr -d '${' | sort -u); do
    check
    grep -q "^$var=" "$root/$env" || fail "/$env does not set $var, which $unit uses"
  done
  # Paths the env file names under /etc/birdseye are in the site directory.
  for path in $(grep -v '^#' "$root/$env" | grep -o '/etc/birdseye/[^ ]*' | sort -u); do
    check
    case "$path" in /etc/birdseye/site/*) ;; *) fail "/$env names $path outside /etc/birdseye/site/" ;; esac
  done
done
check
[ -d "$root/etc/birdseye/site" ] || fail "no /etc/birdseye/site/"

# systemd-analyze verify from the scratch root (with the host's own units for the targets they
# name); any line about a birdseye unit is a failure, whatever the exit code.
cp -rn /lib/systemd/system/. "$units/"
check
if ! (cd "$scratch" && systemd-analyze verify --root="$root" birdseye-node@zone1.service \
    birdseye-aggregator.service > "$scratch/verify.log" 2>&1); then
  fail "systemd-analyze verify: $(cat "$scratch/verify.log")"
elif grep -q birdseye "$scratch/verify.log"; then
  fail "systemd-analyze verify warned: $(grep birdseye "$scratch/verify.log")"
fi

# ---- proto files and examples
for f in usr/share/birdseye/proto/birdseye.proto usr/share/birdseye/proto/foxglove/geometry.proto \
    usr/share/birdseye/proto/foxglove/SceneUpdate.proto \
    usr/share/doc/birdseye-node/examples/node-zone1.env usr/share/doc/birdseye-node/examples/field.yaml \
    usr/share/doc/birdseye-node/examples/zone1.yaml \
    usr/share/doc/birdseye-aggregator/examples/aggregator.env \
    usr/share/doc/birdseye-aggregator/examples/field.yaml; do
  check
  [ -f "$root/$f" ] || fail "no /$f"
done
check
cmp -s "$root/usr/share/birdseye/proto/birdseye.proto" "$repo/proto/birdseye.proto" ||
  fail "/usr/share/birdseye/proto/birdseye.proto is not proto/birdseye.proto"

# ---- conffiles: exactly the files under /etc, each in its package
for package in node aggregator; do
  check
  listed=$(sort "$scratch/control/$package/conffiles" 2>/dev/null || true)
  shipped=$(awk '$1 !~ /^d/ {print $2}' "$scratch/$package.files" | sed -n 's|^\./etc/|/etc/|p' | sort)
  [ -n "$listed" ] && [ "$listed" = "$shipped" ] ||
    fail "birdseye-$package conffiles '$(echo $listed)' are not its files under /etc '$(echo $shipped)'"
done

# ---- the maintainer scripts create the birdseye system user (run with stand-in commands)
stubs=$scratch/stubs
mkdir -p "$stubs"
cat > "$stubs/getent" <<'EOF'
#!/bin/sh
# no birdseye user yet; group video exists
[ "$1" = group ] && [ "$2" = video ] && exit 0
exit 2
EOF
cat > "$stubs/adduser" <<EOF
#!/bin/sh
echo "adduser \$*" >> "$scratch/adduser.log"
EOF
chmod 755 "$stubs/getent" "$stubs/adduser"
for package in node aggregator; do
  rm -f "$scratch/adduser.log"
  check
  PATH="$stubs:$PATH" sh "$scratch/control/$package/postinst" configure ||
    fail "birdseye-$package postinst configure exited $?"
  check
  grep -q -- "--system .*--group .* birdseye$" "$scratch/adduser.log" 2>/dev/null ||
    fail "birdseye-$package postinst does not create the birdseye system user: $(cat "$scratch/adduser.log" 2>/dev/null)"
  check
  dpkg-deb -f "$scratch/debs/birdseye-${package}_${version}_${arch}.deb" Depends | grep -qw adduser ||
    fail "birdseye-$package does not depend on adduser"
done
check
rm -f "$scratch/adduser.log"
PATH="$stubs:$PATH" sh "$scratch/control/node/postinst" configure
grep -qx "adduser birdseye video" "$scratch/adduser.log" || fail "birdseye-node postinst does not add birdseye to group video"

# ---- the node package: no GUI, test or Node.js dependency; the camera plugins recommended
node_deb=$scratch/debs/birdseye-node_${version}_${arch}.deb
check
bash "$repo/deploy/check-node-depends.sh" "$node_deb" || fail "the node package's Depends/Recommends"

echo "package_test: $((checks - failures)) passed, $failures failed"
[ "$failures" -eq 0 ]
