#!/usr/bin/env python3
"""Compares the robot poses of two birdseye-node JSONL outputs of the same frames (the amd64 and
the arm64 node in deploy/build-packages.sh): every frame's detections matched by tag id; prints
the largest differences in x, y (m) and yaw (rad) and exits 1 when the frames or tags differ or a
difference exceeds the tolerances given (defaults: 1e-5 m, 1e-4 rad: the two builds differ in
rounding, GCC contracting a*b+c into fused multiply-adds on arm64 but not on x86-64; measured
6e-8 m and 6e-6 rad, far below the detector's own noise of about 3e-3 rad).
  compare-poses.py A.jsonl B.jsonl [--max-m 1e-5] [--max-rad 1e-4]"""
import argparse
import json
import math
import sys


def poses(path):
    frames = {}
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            msg = json.loads(line)
            if "frame" not in msg or "detections" not in msg:
                continue
            frames[msg["frame"]] = {d["tag"]: (d["x"], d["y"], d["yaw"]) for d in msg["detections"]
                                    if "x" in d}
    return frames


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--max-m", type=float, default=1e-5)
    ap.add_argument("--max-rad", type=float, default=1e-4)
    args = ap.parse_args()
    a, b = poses(args.a), poses(args.b)
    if not a:
        print(f"compare-poses: no poses in {args.a}")
        return 1
    if set(a) != set(b):
        print(f"compare-poses: frames differ: {len(a)} in {args.a}, {len(b)} in {args.b}")
        return 1
    max_m = max_rad = 0.0
    count = 0
    for frame, tags in a.items():
        if set(tags) != set(b[frame]):
            print(f"compare-poses: frame {frame}: tags {sorted(tags)} against {sorted(b[frame])}")
            return 1
        for tag, (x, y, yaw) in tags.items():
            bx, by, byaw = b[frame][tag]
            max_m = max(max_m, abs(x - bx), abs(y - by))
            max_rad = max(max_rad, abs(math.remainder(yaw - byaw, 2 * math.pi)))
            count += 1
    print(f"compare-poses: {len(a)} frames, {count} poses; max difference {max_m:.3g} m, {max_rad:.3g} rad")
    return 0 if max_m <= args.max_m and max_rad <= args.max_rad else 1


if __name__ == "__main__":
    sys.exit(main())
