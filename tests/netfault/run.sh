#!/usr/bin/env bash
# The network fault test for longer runs, outside CI: nodes and aggregator in two network
# namespaces, SECONDS of simulated robots (real time), LOSS percent of the IP packets dropped on
# each veth ingress by BPF, 50 +- JITTER ms added each way by birdseye-netfault-proxy. Prints the
# figures (loss, track continuity, position errors, clock offsets) and the test's verdict.
#
#   tests/netfault/run.sh [SECONDS=300] [LOSS=5] [JITTER=20]
#
# Run as root from the repository root after building tests_netfault_test (it needs
# birdseye-node, birdseye-source-sim, birdseye-aggregator and birdseye-netfault-proxy built).
# BIRDSEYE_BUILD_DIR picks another build tree (default build); BIRDSEYE_NETFAULT_NODE_ARGS adds
# flags to the nodes, e.g. "--ping-period 1 --clock-window 8 --clock-best 0.125" for the clock
# estimate before issue 12.
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${BIRDSEYE_BUILD_DIR:-build}"
test_bin="$build/tests/tests_netfault_test"
[ -x "$test_bin" ] || { echo "run.sh: error: $test_bin not built (cmake --build $build --target tests_netfault_test)" >&2; exit 2; }
BIRDSEYE_BUILD_DIR="$build" BIRDSEYE_NETFAULT_SECONDS="${1:-300}" BIRDSEYE_NETFAULT_LOSS="${2:-5}" \
  BIRDSEYE_NETFAULT_JITTER="${3:-20}" exec "$test_bin"
