#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for SECONDS each (outside CI; CI runs the replay
# tests fuzz/NAME_replay instead):
#   tests/fuzz/run.sh SECONDS [TARGET...]      (default: every target; names as in corpus/)
# Takes the machine-wide build lock once (/tmp/birdseye-build.lock) and, holding it, builds
# build-fuzz (clang-14, -DBIRDSEYE_BUILD_FUZZ=ON: libFuzzer + ASan + UBSan on every library the
# targets use) at -j2, then runs the targets two at a time (the machine has two cores): about
# 5 x SECONDS of wall time for the 10 targets, plus the build (~5 min from scratch). Each target starts from
# the committed seeds (corpus/NAME, read only) and its own growing corpus in
# build-fuzz/fuzz-corpus/NAME; crashes, leaks, timeouts (10 s) and out-of-memory (2 GB) inputs
# go to build-fuzz/fuzz-artifacts/NAME/. Prints executions and crashes per target; exits 1
# when any target crashed. Environment: FUZZ_BUILD (default build-fuzz), FUZZ_PARALLEL (2).
set -euo pipefail
cd "$(dirname "$0")/../.."
[ $# -ge 1 ] && [[ "$1" =~ ^[0-9]+$ ]] || { echo "usage: tests/fuzz/run.sh SECONDS [TARGET...]" >&2; exit 2; }
seconds=$1
shift
build=${FUZZ_BUILD:-build-fuzz}
parallel=${FUZZ_PARALLEL:-2}
lock=/tmp/birdseye-build.lock
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for d in tests/fuzz/corpus/*/; do targets+=("$(basename "$d")"); done
fi
command -v clang++-14 >/dev/null || { echo "run.sh: clang++-14 not found (deploy/install-deps.sh --role fuzz)" >&2; exit 1; }
if [ -z "${BIRDSEYE_FUZZ_LOCKED:-}" ]; then
  BIRDSEYE_FUZZ_LOCKED=1 exec flock "$lock" "$0" "$seconds" "${targets[@]}"
fi

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
t0=$(date +%s)
mkdir -p "$build"
env CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DBIRDSEYE_BUILD_FUZZ=ON -DBIRDSEYE_BUILD_TESTS=OFF -DBIRDSEYE_BUILD_BENCHMARKS=OFF -DBIRDSEYE_BUILD_VIEWER=OFF \
  "${launcher[@]}" > "$build/fuzz_configure.log" 2>&1 || { cat "$build/fuzz_configure.log"; exit 1; }
build_args=()
for t in "${targets[@]}"; do build_args+=(--target "fuzz_$t"); done
cmake --build "$build" -j2 "${build_args[@]}" > "$build/fuzz_build.log" 2>&1 ||
  { tail -40 "$build/fuzz_build.log"; exit 1; }
echo "run.sh: built ${#targets[@]} targets in $(( $(date +%s) - t0 )) s"

# One target for SECONDS; its summary line goes to $build/fuzz-logs/NAME.summary.
run_one() {
  local name=$1 bin="$build/tests/fuzz/fuzz_$1" work="$build/fuzz-corpus/$1" art="$build/fuzz-artifacts/$1/"
  local log="$build/fuzz-logs/$1.log"
  rm -rf "$art"  # what an earlier run found is in its log
  mkdir -p "$work" "$art" "$build/fuzz-logs"
  local rc=0
  "$bin" "$work" "tests/fuzz/corpus/$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$art" > "$log" 2>&1 || rc=$?
  local execs crashes units
  execs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' | tail -1)
  crashes=$(find "$art" -type f | wc -l)
  units=$(find "$work" -type f | wc -l)
  printf '%-12s %12s executions %6s exec/s  %3s crashes  corpus %5s  (exit %s)\n' "$name" "${execs:-?}" \
    "$(( ${execs:-0} / (seconds > 0 ? seconds : 1) ))" "$crashes" "$units" "$rc" > "$build/fuzz-logs/$name.summary"
}

i=0
while [ $i -lt ${#targets[@]} ]; do
  batch=("${targets[@]:$i:$parallel}")
  for n in "${batch[@]}"; do run_one "$n" & done
  wait
  for n in "${batch[@]}"; do cat "$build/fuzz-logs/$n.summary"; done
  i=$((i + parallel))
done
failed=0
for n in "${targets[@]}"; do
  grep -qE ' 0 crashes .*\(exit 0\)' "$build/fuzz-logs/$n.summary" || failed=1
done
echo "run.sh: ${#targets[@]} targets x $seconds s in $(( $(date +%s) - t0 )) s; logs in $build/fuzz-logs, inputs that failed in $build/fuzz-artifacts"
exit "$failed"
