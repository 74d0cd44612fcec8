#!/usr/bin/env bash
# End to end: a simulated recording fused offline by each method gives a
# recording of fused frames and an error against the ground truth; three
# people walking side by side keep three ids; the time alignment and the
# look-ahead each bring the error down.
set -euo pipefail
trimo="$1"
data="$2"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

"$trimo" simulate --motion arm_swing --rig thesis4 --seconds 3 --seed 2 --out "$dir/in.trec" 2>/dev/null >/dev/null
for m in trimo nls linear geometric; do
  "$trimo" fuse "$dir/in.trec" --method "$m" --out "$dir/$m.trec" --json > "$dir/$m.json"
done
"$trimo" info --json "$dir/trimo.trec" > "$dir/info.json"
python3 - "$dir" <<'PY'
import json, os, sys
d = sys.argv[1]
for m in ("trimo", "nls", "linear", "geometric"):
    s = json.load(open(os.path.join(d, m + ".json")))
    assert s["method"] == m
    assert s["has_ground_truth"] is True
    # 3 s at 30 Hz.
    assert 80 <= s["fused_frames"] <= 91, s["fused_frames"]
    # One person standing still: one id.
    assert s["people"] == 1, s["people"]
    # Joints are where people are: far inside the 4.5 m range of a sensor.
    assert 0 < s["mae_m"] < 1.0, s["mae_m"]
info = json.load(open(os.path.join(d, "info.json")))
assert info["messages"]["fused_frame"] >= 80, info["messages"]
assert info["has_ground_truth"] is True
PY
if "$trimo" fuse "$dir/in.trec" --method kalman --out "$dir/x.trec" 2> "$dir/err"; then
  echo "fuse accepted an unknown method" >&2; exit 1
fi
grep -q "kalman" "$dir/err"
if "$trimo" fuse "$dir/missing.trec" --out "$dir/x.trec" 2> "$dir/err"; then
  echo "fuse accepted a missing recording" >&2; exit 1
fi
grep -q "missing.trec" "$dir/err"
# Three CMU walkers 1.2 m apart on ring8, 20 s (each walks the clip
# forward and back): three ids, each all the way.
"$trimo" simulate --rig ring8 --motion "$data/mocap/cmu/35_01.amc" \
  --motion "$data/mocap/cmu/131_01.bvh" --motion "$data/mocap/cmu/35_01.amc" \
  --seconds 20 --seed 3 --quiet --out "$dir/three.trec" > /dev/null
"$trimo" fuse "$dir/three.trec" --out "$dir/three-fused.trec" --json --quiet \
  > "$dir/three.json"
# One walker on thesis4, fused as captured, aligned in real time, and with
# a 50 ms look-ahead.
"$trimo" simulate --motion "$data/mocap/cmu/35_01.amc" --seconds 10 --seed 4 \
  --quiet --out "$dir/walk.trec" > /dev/null
"$trimo" fuse "$dir/walk.trec" --no-align --out "$dir/w1.trec" --json --quiet > "$dir/w1.json"
"$trimo" fuse "$dir/walk.trec" --out "$dir/w2.trec" --json --quiet > "$dir/w2.json"
"$trimo" fuse "$dir/walk.trec" --smooth 0.05 --out "$dir/w3.trec" --json --quiet > "$dir/w3.json"
python3 - "$dir" <<'PY'
import json, os, sys
d = sys.argv[1]
three = json.load(open(os.path.join(d, "three.json")))
assert three["people"] == 3, three["people"]
assert three["live_session"] is False, three
captured, aligned, smoothed = (
    json.load(open(os.path.join(d, f)))["mae_m"] for f in ("w1.json", "w2.json", "w3.json"))
# A walker's joints move 1-3 m/s; views up to 33 ms old are off by up to
# 3-10 cm as captured. Aligned they lose that, less what carrying a
# noisy velocity on costs; a look-ahead interpolates instead.
assert aligned < captured, (aligned, captured)
assert smoothed < aligned, (smoothed, aligned)
PY
echo "fuse smoke test passed"
