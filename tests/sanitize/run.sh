#!/usr/bin/env bash
# The unit tests and the loopback end-to-end test under AddressSanitizer and UndefinedBehaviorSanitizer:
#   tests/sanitize/run.sh [BUILD_DIR]     (default build-asan; run from anywhere in the repository)
# Configures BUILD_DIR with -DBIRDSEYE_SANITIZE=address,undefined (no benchmarks), builds it at -j2
# one directory at a time through the machine-wide build lock (/tmp/birdseye-build.lock, so that
# other builds interleave), then runs `ctest -L unit` and tests/loopback_test under the same lock.
# A sanitizer finding aborts the test that trips it (-fno-sanitize-recover=all), so it fails.
# Prints the tests passed and the wall time of each step; exits non-zero when any test failed.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build-asan}
lock=/tmp/birdseye-build.lock
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

# Leaks are findings too; the suppressions file names the third-party ones (none of birdseye's).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
if [ -f tests/sanitize/lsan.supp ]; then
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/sanitize/lsan.supp:print_suppressions=0}
fi

t0=$(date +%s)
# -O1: about half the compile time of Release's -O3 on two cores, and still a fast enough run.
flock "$lock" cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" -DBIRDSEYE_SANITIZE=address,undefined \
  -DBIRDSEYE_BUILD_BENCHMARKS=OFF "${launcher[@]}" > /dev/null
# One directory's targets per lock hold, bottom to top, then everything left.
for dir in proto core remote node aggregator logtool eval fleet viewer sim calib plan demo tests; do
  [ -f "$build/$dir/Makefile" ] || continue
  flock "$lock" make -C "$build/$dir" -j2 --no-print-directory all > "$build/sanitize_build_$dir.log" 2>&1 ||
    { tail -40 "$build/sanitize_build_$dir.log"; exit 1; }
done
flock "$lock" cmake --build "$build" -j2 > "$build/sanitize_build_all.log" 2>&1 || { tail -40 "$build/sanitize_build_all.log"; exit 1; }
t1=$(date +%s)
echo "sanitize: built $build in $((t1 - t0)) s"

status=0
cd "$build"
flock "$lock" ctest -L unit --output-on-failure --timeout 900 -j2 > sanitize_unit.log 2>&1 || status=1
grep -E "tests passed|tests failed" sanitize_unit.log || true
grep -E "^\s+[0-9]+ - .*(Failed|Timeout|Exception)" sanitize_unit.log || true
t2=$(date +%s)
echo "sanitize: unit label in $((t2 - t1)) s"
flock "$lock" ctest -R 'tests/loopback_test' --output-on-failure --timeout 900 > sanitize_loopback.log 2>&1 || status=1
grep -E "tests passed|tests failed" sanitize_loopback.log || true
t3=$(date +%s)
echo "sanitize: loopback in $((t3 - t2)) s"
[ "$status" -eq 0 ] && echo "sanitize: all passed" || echo "sanitize: FAILURES (see $build/sanitize_unit.log, sanitize_loopback.log)"
exit "$status"
