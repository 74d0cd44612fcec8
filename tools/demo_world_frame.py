#!/usr/bin/env python3
"""Runs `trimo demo` several times and tabulates its world frame.

Per run (seeds 1..N): whether the wand's floor marks were found, which
frame the calibration took (floor-marks, floor-plane, person,
reference-sensor), and
that frame against the simulator's truth (up's angle off, the origin's
distance). With --hogs K, K processes keep the CPU busy beside the demo
(a second build's load). Targets (docs/calibration.md): floor marks within
0.5 degrees and 5 cm, the people's fallback within 1.5 degrees and 20 cm.

  tools/demo_world_frame.py build/trimo --rig thesis4 --runs 30 [--hogs 2]
"""
import argparse
import json
import os
import multiprocessing
import subprocess
import sys
import tempfile


def hog():
    while True:
        pass


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("trimo", help="the trimo binary")
    p.add_argument("--rig", default="thesis4")
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--first-seed", type=int, default=1)
    p.add_argument("--seconds", type=float, default=20)
    p.add_argument("--hogs", type=int, default=0,
                   help="busy processes beside each run (default 0)")
    a = p.parse_args()
    hogs = [multiprocessing.Process(target=hog, daemon=True)
            for _ in range(a.hogs)]
    for h in hogs:
        h.start()
    print(f"{'seed':>4}  {'frame':<16} {'up deg':>7} {'origin mm':>9}  "
          f"{'load':>5}  ok")
    found = within = 0
    worst_tilt = worst_origin = 0.0
    try:
        for seed in range(a.first_seed, a.first_seed + a.runs):
            with tempfile.TemporaryDirectory() as out:
                r = subprocess.run(
                    [a.trimo, "demo", "--no-viewer", "--quiet", "--json",
                     "--rig", a.rig, "--seed", str(seed),
                     "--seconds", str(a.seconds), "--out", out],
                    capture_output=True, text=True)
            if r.returncode != 0:
                print(f"{seed:>4}  demo failed: {r.stderr.strip()[-200:]}")
                continue
            j = json.loads(r.stdout)
            frame = j.get("world_frame", "?")
            tilt = j.get("world_frame_tilt_deg", float("nan"))
            origin = j.get("world_frame_origin_m", float("nan"))
            marks = bool(j.get("floor_marks_found"))
            found += marks
            ok = (tilt <= 0.5 and origin <= 0.05) if marks else (
                frame in ("person", "floor-plane") and tilt <= 1.5 and origin <= 0.2)
            within += ok
            worst_tilt = max(worst_tilt, tilt)
            worst_origin = max(worst_origin, origin)
            # The machine's load over the last minute: what the run shared
            # the CPU with (hogs, a build, other runs).
            load = os.getloadavg()[0]
            print(f"{seed:>4}  {frame:<16} {tilt:7.2f} {1000 * origin:9.0f}  "
                  f"{load:5.2f}  {'yes' if ok else 'NO'}", flush=True)
    finally:
        for h in hogs:
            h.terminate()
    print(f"{a.rig}, {a.runs} runs, {a.hogs} hogs: floor marks found in "
          f"{found}, within the targets {within}; worst up {worst_tilt:.2f} "
          f"deg, worst origin {1000 * worst_origin:.0f} mm")
    return 0 if within == a.runs else 1


if __name__ == "__main__":
    sys.exit(main())
