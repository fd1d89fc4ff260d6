#!/usr/bin/env bash
# The unit tests and the loopback end-to-end test under AddressSanitizer and UndefinedBehaviorSanitizer:
#   tests/sanitize/run.sh [BUILD_DIR]     (default build-asan; run from anywhere in the repository)
# Takes the machine-wide build lock once (/tmp/birdseye-build.lock) and, holding it, configures
# BUILD_DIR with -DBIRDSEYE_SANITIZE=address,undefined (-O1, no benchmarks), builds it at -j2 and
# runs `ctest -L unit` and tests/loopback_test. A sanitizer finding aborts the test that trips it
# (-fno-sanitize-recover=all), so it fails. Prints the tests passed and the wall time of each
# step; exits non-zero when any test failed.
# SANITIZE_DIRS="core tests/fuzz" builds and tests only those folders' targets (their unit tests;
# no loopback test), for a shorter run.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build-asan}
lock=/tmp/birdseye-build.lock
if [ -z "${BIRDSEYE_SANITIZE_LOCKED:-}" ]; then
  BIRDSEYE_SANITIZE_LOCKED=1 exec flock "$lock" "$0" "$build"
fi
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

# Leaks are findings too (LeakSanitizer, on with ASan).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

t0=$(date +%s)
mkdir -p "$build"
# -O1: about half the compile time of Release's -O3 on two cores, and still a fast enough run.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" -DBIRDSEYE_SANITIZE=address,undefined \
  -DBIRDSEYE_BUILD_BENCHMARKS=OFF "${launcher[@]}" > "$build/sanitize_configure.log" 2>&1 ||
  { tail -40 "$build/sanitize_configure.log"; exit 1; }
if [ -n "${SANITIZE_DIRS:-}" ]; then
  for dir in $SANITIZE_DIRS; do
    make -C "$build/$dir" -j2 --no-print-directory all > "$build/sanitize_build.log" 2>&1 ||
      { tail -40 "$build/sanitize_build.log"; exit 1; }
  done
else
  cmake --build "$build" -j2 > "$build/sanitize_build.log" 2>&1 || { tail -40 "$build/sanitize_build.log"; exit 1; }
fi
t1=$(date +%s)
echo "sanitize: built $build in $((t1 - t0)) s"

status=0
log="$PWD/$build/sanitize_test.log"
: > "$log"
if [ -n "${SANITIZE_DIRS:-}" ]; then
  for dir in $SANITIZE_DIRS; do
    (cd "$build/$dir" && ctest -L unit --output-on-failure --timeout 900 -j2 >> "$log" 2>&1) || status=1
  done
else
  (cd "$build" && ctest -L unit --output-on-failure --timeout 900 -j2 >> "$log" 2>&1) || status=1
  (cd "$build" && ctest -R 'tests/loopback_test' --output-on-failure --timeout 900 >> "$log" 2>&1) || status=1
fi
grep -E "tests passed|tests failed|\*\*\*Failed|Timeout|Exception" "$log" || true
echo "sanitize: tests in $(( $(date +%s) - t1 )) s (log: $log)"
[ "$status" -eq 0 ] && echo "sanitize: all passed" || echo "sanitize: FAILURES (see $log)"
exit "$status"
