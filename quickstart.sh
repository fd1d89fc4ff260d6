#!/usr/bin/env bash
# birdseye quick start. Installs what is missing (Debian 12 packages), builds, then:
#   ./quickstart.sh demo [OUT]   the multi-zone demo: 6 simulated zones, one birdseye-node process
#                                each, one birdseye-aggregator on loopback, scored against truth
#   ./quickstart.sh zone-demo [OUT]  one zone from scratch: calibrate it from simulated chessboard
#                                and floor views, run the node on its frames, print accuracy
#   ./quickstart.sh test         build and run every test (what CI runs)
#   ./quickstart.sh bench        build and run the benchmarks
set -euo pipefail
cd "$(dirname "$0")"
job=${1:-demo}
build=${BIRDSEYE_BUILD:-build}

bash deploy/install-deps.sh
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)"

case "$job" in
  demo)
    "$build"/demo/birdseye-demo --out "${2:-out/demo}"
    ;;
  zone-demo)
    out=${2:-out/zone-demo}
    rm -rf "$out"
    echo; echo "== 1/5 simulate one 1280x720 zone: 16 chessboard views, a floor view, 60 robot frames"
    "$build"/sim/birdseye-sim zone --out "$out" --frames 60 --views 16 --noise 1.5 --blur 0.6
    echo; echo "== 2/5 camera intrinsics from the chessboard views"
    "$build"/calib/birdseye-calib intrinsics --images "$out"/calib --board chessboard --cols 9 --rows 6 \
      --square 0.04 --out "$out"/camera.yaml
    echo; echo "== 3/5 zone registration from the floor tags"
    "$build"/calib/birdseye-calib zone --camera "$out"/camera.yaml --field "$out"/field.yaml \
      --image "$out"/floor.png --out "$out"/zone.yaml --overlay "$out"/overlay.png
    echo; echo "== 4/5 the node on the robot frames (ray-plane mapping at each robot's tag height)"
    "$build"/node/birdseye-node --zone "$out"/zone.yaml --field "$out"/field.yaml \
      --source images:"$out"/frames --output jsonl:"$out"/detections.jsonl
    "$build"/node/birdseye-node --zone "$out"/zone.yaml --field "$out"/field.yaml --log-level warn \
      --source images:"$out"/frames --output jsonl:"$out"/detections_homography.jsonl --mapping homography
    echo; echo "== 5/5 accuracy against the simulator's truth"
    echo "-- birdseye (ray-plane at tag height):"
    "$build"/sim/birdseye-sim score --truth "$out"/truth/robots.jsonl --detections "$out"/detections.jsonl \
      --json "$out"/summary.json
    echo "-- the published method (one floor homography, tag height ignored), same frames:"
    "$build"/sim/birdseye-sim score --truth "$out"/truth/robots.jsonl --detections "$out"/detections_homography.jsonl \
      --json "$out"/summary_homography.json
    echo; echo "wrote $out (overlay.png shows the registration; summary.json the figures)"
    ;;
  test)
    # The reference readers the tests check birdseye's files against (npm registry).
    if command -v npm >/dev/null; then
      npm install --prefix tests/js --no-package-lock --no-audit --no-fund --loglevel=error
    else
      echo "quickstart: npm not found; the @mcap/core compatibility test will be skipped" >&2
    fi
    cd "$build"
    ctest --output-on-failure -j"$(nproc)" --timeout 900
    ;;
  bench)
    "$build"/node/node_benchmark
    "$build"/aggregator/aggregator_benchmark
    echo "units: m" > "$build"/bench_field.yaml
    xvfb-run -a -s "-screen 0 1400x800x24" "$build"/viewer/birdseye-viewer --field "$build"/bench_field.yaml \
      --synthetic 50 --trail 10 --bench 5
    ;;
  *)
    echo "usage: $0 demo [OUT] | zone-demo [OUT] | test | bench" >&2
    exit 2
    ;;
esac
