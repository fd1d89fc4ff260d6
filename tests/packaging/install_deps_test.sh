#!/usr/bin/env bash
# deploy/install-deps.sh's roles, listed without installing: the node role (a Pi's native build)
# names none of the GUI, aruco, benchmark or Node.js packages; every role's list is part of
# "all" (the default, what CI and quickstart.sh install); unknown roles exit 2.
set -euo pipefail
script="$(cd "$(dirname "$0")/../.." && pwd)/deploy/install-deps.sh"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; fi; }

node=$(bash "$script" --role node --list)
for p in libglfw3-dev libimgui-dev libgl-dev libgl1-mesa-dri libopencv-contrib-dev libbenchmark-dev nodejs npm xvfb; do
  check '! grep -qx "$p" <<< "$node"' "the node role lists $p"
done
for p in cmake libapriltag-dev libopencv-dev libgstreamer1.0-dev gstreamer1.0-plugins-good libsystemd-dev libzstd-dev libgtest-dev; do
  check 'grep -qx "$p" <<< "$node"' "the node role lacks $p"
done
check '! grep -Eq "glfw|imgui|libgl|aruco|contrib|benchmark|nodejs|^npm$" <<< "$node"' "the node role names a GUI, aruco, benchmark or Node.js package"

all=$(bash "$script" --list)
default=$(bash "$script" --role all --list)
check '[ "$all" = "$default" ]' "--role all is not the default"
for role in node aggregator viewer tools node,aggregator,tools; do
  list=$(bash "$script" --role "$role" --list)
  missing=$(comm -23 <(sort <<< "$list") <(sort <<< "$all"))
  check '[ -z "$missing" ]' "--role $role lists packages 'all' lacks: $missing"
done
check 'grep -qx libcivetweb-dev <<< "$(bash "$script" --role aggregator --list)"' "the aggregator role lacks civetweb"
check 'grep -qx npm <<< "$(bash "$script" --role aggregator --list)"' "the aggregator role lacks npm (the MCAP reader tests)"
check 'grep -qx libglfw3-dev <<< "$(bash "$script" --role viewer --list)"' "the viewer role lacks glfw"
check 'grep -qx libopencv-contrib-dev <<< "$(bash "$script" --role tools --list)"' "the tools role lacks aruco"
check '[ "$(sort <<< "$all" | uniq -d)" = "" ]' "a package listed twice"

set +e
out=$(bash "$script" --role desktop --list 2>&1); status=$?
set -e
check '[ "$status" -eq 2 ]' "an unknown role exits $status, not 2"
check 'grep -q "got '"'"'desktop'"'"'" <<< "$out"' "the unknown role is not named: $out"
[ "$fail" -eq 0 ] && echo "install-deps roles: ok ($(wc -l <<< "$node") node packages, $(wc -l <<< "$all") in all)"
exit "$fail"
