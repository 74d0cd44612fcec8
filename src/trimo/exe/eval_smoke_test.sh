#!/usr/bin/env bash
# End to end: every `trimo eval` table runs and its --json rows carry the
# named SI fields; on Gaussian errors trimo's fusion reaches the
# Cramer-Rao bound computed for the same configuration.
set -euo pipefail
trimo="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

"$trimo" eval methods --sets 400 --json > "$dir/methods.json"
"$trimo" eval solver --sets 300 --json > "$dir/solver.json"
"$trimo" eval tracking --seconds 4 --json > "$dir/tracking.json"
"$trimo" eval occlusion --seconds 3 --json > "$dir/occlusion.json"
"$trimo" eval calibration --rig thesis4 --seconds 8 --json > "$dir/calibration.json" 2>/dev/null
"$trimo" eval sync --seconds 5 --json > "$dir/sync.json" 2>/dev/null
"$trimo" eval alignment --sets 4 --seconds 20 --json > "$dir/alignment.json" 2>/dev/null
"$trimo" eval kinematics --rig thesis4 --seconds 20 --json --quiet > "$dir/kinematics.json"
python3 - "$dir" <<'PY'
import json, sys, os
d = sys.argv[1]
load = lambda n: json.load(open(os.path.join(d, n)))
m = load("methods.json")
assert m["table"] == "methods"
for row in m["rows"]:
    for key in ("method", "sensors", "mae_m", "std_m", "rmse_m", "crlb_m", "efficiency"):
        assert key in row, (key, row)
    if row["noise"] == "gaussian" and row["method"] == "trimo":
        # 400 trials: the RMSE estimate itself has ~3.5 % spread.
        assert 0.88 < row["efficiency"] < 1.12, row
methods = {r["method"] for r in m["rows"]}
assert methods == {"geometric", "linear", "nls", "trimo"}, methods
assert {r["sensors"] for r in m["rows"]} == {3, 4, 8, 16}
s = load("solver.json")
assert len([r for r in s["rows"] if r["method"] == "nls"]) == 12
for name in ("tracking.json", "occlusion.json"):
    t = load(name)
    assert t["rows"], name
    for row in t["rows"]:
        assert "method" in row and "mae_m" in row, row
        assert row["mae_m"] >= 0
c = load("calibration.json")
poses = [r for r in c["rows"] if r["part"] == "sensor pose" and r.get("sensor") not in ("all", None)]
assert {r["method"] for r in poses} == {"wand", "two-position", "skeleton"}, poses
for row in poses:
    for key in ("method", "sensor", "position_error_m", "rotation_error_deg"):
        assert key in row, (key, row)
# With the moving wand every sensor is placed to centimetres and a degree
# even with a short session (the targets, 5 mm and 0.3 deg, are for 20 s).
for row in poses:
    if row["method"] == "wand":
        assert row["position_error_m"] < 0.03 and row["rotation_error_deg"] < 1, row
sync = load("sync.json")
for row in sync["rows"]:
    for key in ("p50_ms", "p99_ms", "max_ms", "converge_s"):
        assert key in row, (key, row)
assert any(r["network"].startswith("loopback") for r in sync["rows"])
joints = {r["joint"] for r in load("tracking.json")["rows"]}
assert {"head", "shoulder", "elbow", "wrist", "hip", "knee", "ankle"} <= joints, joints
a = load("alignment.json")
for rig in ("thesis4", "ring8"):
    rows = {r["mode"]: r for r in a["rows"] if r["rig"] == rig}
    live = rows["own phases, aligned (live)"]
    captured = rows["own phases, as captured"]
    # Views up to 33 ms old cost a walker's fused joints centimetres;
    # aligned, the live pipeline comes within 10 % of sensors triggered
    # together on thesis4 (4 seeds: 3 %). On ring8 the sensors' own phases
    # cost 20-22 % (4 and 8 seeds), interpolated between frames as much:
    # not the alignment (docs/accuracy.md, "Time alignment").
    bound = 1.10 if rig == "thesis4" else 1.30
    assert live["vs_reference"] < bound, live
    assert captured["mae_m"] > live["mae_m"], (captured, live)
import math
k = {r["method"]: r for r in load("kinematics.json")["rows"]
     if r["motion"] == "CMU walk 35_01"}
deg = lambda r, key: math.degrees(r[key])
t = k["trimo"]
# 4 sensors on the CMU walk: hip flexion within 5 degrees of the same
# inverse kinematics on the true joints, elbows within 7; cadence within
# 2 %, step length within 3 cm, stride time within 20 ms. The knees: within
# 7 degrees since the error model has the bones' fast wobble, the trunk's
# turn toward each sensor and sustained failures (docs/kinematics.md: 5.6
# degrees measured, the 5-degree target waits on fusion that outvotes the
# failures).
assert deg(t, "hip_flexion_rad") < 5 and deg(t, "knee_rad") < 7, t
assert deg(t, "elbow_rad") < 7, t
assert t["cadence_error"] < 0.02 and t["step_length_error_m"] < 0.03, t
assert t["stride_time_error_s"] < 0.02, t
# The knee against the true thigh and shank, without the model.
assert deg(t, "knee_segments_rad") < 7, t
assert deg(k["nls"], "knee_rad") > deg(t, "knee_rad"), k["nls"]
PY
# Bad options are refused with exit code 2.
if "$trimo" eval tracking --rig nowhere.json > /dev/null 2> "$dir/err"; then
  echo "eval accepted a missing rig file" >&2; exit 1
fi
grep -q "nowhere.json" "$dir/err"

# Realism: the reference sessions, and a recording's sensors measured from
# the file; a file that is neither kind is refused by name.
"$trimo" eval realism --seconds 5 --json > "$dir/realism.json" 2>/dev/null
"$trimo" simulate --motion arm_swing --rig thesis3 --seconds 5 \
  --out "$dir/swing.trec" > /dev/null 2>&1
"$trimo" eval realism "$dir/swing.trec" --json > "$dir/realism_file.json" 2>/dev/null
python3 - "$dir" <<'PY'
import json, sys, os
d = sys.argv[1]
ref = json.load(open(os.path.join(d, "realism.json")))
streams = [r for r in ref["rows"]
           if r["sensor"] != "-" and not r["sensor"].startswith("pair")]
# thesis3 and thesis4 static and swinging, a Kinect v2 pair, two Azure pairs.
assert len(streams) == 20, len(streams)
pairs = [r for r in ref["rows"] if r["sensor"].startswith("pair")]
assert len(pairs) == 3 and all(0 < p["pair_median_m"] < 0.2 for p in pairs), pairs
real = [r for r in ref["rows"] if r["sensor"] == "-"]
assert len(real) == 4 and real[0]["trunk_robust_m"] == 0.0002, real
f = json.load(open(os.path.join(d, "realism_file.json")))
rows = [r for r in f["rows"] if r["sensor"] != "-"]
assert [r["sensor"] for r in rows] == ["1", "2", "3"], rows
for r in rows:
    assert r["source"] == "swing.trec", r
    for key in ("trunk_robust_m", "limb_std_m", "extremity_jumps",
                "bone_length_std_m", "inferred_share", "verdict"):
        assert key in r, (key, r)
    # Simulated at 2 m: the trunk jitter is a fraction of a millimetre.
    assert 0 < r["trunk_robust_m"] < 0.001, r
PY
echo "not a recording" > "$dir/notes.txt"
if "$trimo" eval realism "$dir/notes.txt" > /dev/null 2> "$dir/err"; then
  echo "eval realism accepted a text file" >&2; exit 1
fi
grep -q "notes.txt: neither a trimo recording" "$dir/err"
echo "eval smoke test passed"

# The sweep, short: two walks on four sensors, one seed each. No run may
# be mirrored, and the wand calibration with the walker in view must
# place every sensor within the targets (5 mm, 0.3 degrees). With side
# views turned and limbs failing, trimo's fusion must do better than the
# plain information-weighted mean of the views and than itself with the
# views as reported, on the error, the share over 10 cm and the trunk's
# turn.
for motion in walk_arm_swing "$TRIMO_DATA_DIR/mocap/cmu/131_01.bvh"; do
  "$trimo" eval sweep --rig thesis4 --sets 1 --seconds 6 --motion "$motion" \
    --json > "$dir/sweep.json" 2>/dev/null
  python3 - "$dir/sweep.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
runs = [r for r in t["rows"] if r["motion"] != "all"]
assert len(runs) == 1, runs
for r in runs:
    assert r["mirrored_share"] < 0.05, r
    # Mirrored, the sided joints would be tens of centimetres off.
    assert r["mirrored_mae_m"] > 3 * r["sided_mae_m"], r
    assert r["worst_position_error_m"] < 0.005, (r, t["notes"])
    assert r["worst_rotation_error_deg"] < 0.3, (r, t["notes"])
    assert r["verdict"] == "ok", r
    for other in ("before_", "plain_"):
        for measure in ("mae_m", "over_10cm_share", "shoulder_turn_rms_deg",
                        "hip_turn_rms_deg"):
            assert r[measure] < r[other + measure], (measure, other, r)
PY
done
# A Kinect file and its marker file in KERAAL's layout, made here: every
# cluster still but the hands, which move apart and together; each joint
# where its cluster is (KeraalClusterOf), at 30 and 60 Hz. Measured, the pair comes back paired at 2 marker frames per
# Kinect frame with (nearly) nothing left over.
python3 - "$dir" <<'PY'
import math, os, sys
d = sys.argv[1]
cluster_of = [13, 4, 14, 14, 8, 3, 1, 10, 7, 2, 0, 9, 13, 6, 16, 12, 13, 5,
              15, 11, 4, 10, 10, 9, 9]
def clusters(t):
    apart = 0.3 + 0.15 * math.sin(2 * math.pi * t / 1.7) + 0.05 * math.sin(7 * t)
    pos = [(0.1 * c, 0.05 * (c % 3), 0.5 + 0.05 * c) for c in range(17)]
    pos[0], pos[1] = (-0.2, 0.2, 0.95), (0.2, 0.2, 0.95)  # forearms
    pos[2], pos[3] = (-0.2, 0.0, 1.2), (0.2, 0.0, 1.2)    # upper arms
    pos[9] = (-apart / 2, 0.3, 0.9)   # right hand
    pos[10] = (apart / 2, 0.3, 0.9)   # left hand
    return pos
with open(os.path.join(d, "k.txt"), "w") as k:
    for n in range(200):
        p = clusters(n / 30)
        # The camera: x left of the lab's, y up (the lab's z), z ahead.
        k.write(" ".join("%.6f %.6f %.6f 0 0 0 1" % (-p[c][0], p[c][2], p[c][1])
                         for c in cluster_of) + "\r\n")
with open(os.path.join(d, "m.txt"), "w") as m:
    for n in range(402):
        p = clusters(n / 60)
        m.write(" ".join("%.3f %.3f %.3f 0 0 0 1" % tuple(1000 * x for x in p[c])
                         for c in range(17)) + "\r\n")
PY
"$trimo" eval bias "$dir/k.txt" "$dir/m.txt" --json --quiet > "$dir/keraal.json"
python3 - "$dir/keraal.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
rms = [r for r in t["rows"] if r["measure"].endswith("residual RMS, mm")]
assert len(rms) == 3, t["rows"]
for r in rms:
    assert r["value"] < 1.0, r   # mm: the file's rounding, nothing else
paired = [n for n in t["notes"] if "marker frames per Kinect frame" in n]
assert len(paired) == 1 and "2.00" in paired[0], t["notes"]
assert "swapped" not in paired[0], paired   # each forearm nearer its hand
PY
# A lone file, or one that is not KERAAL's, is refused, saying why.
if "$trimo" eval bias "$dir/k.txt" --quiet 2> "$dir/err"; then
  echo "eval bias took a Kinect file without its markers" >&2; exit 1
fi
grep -q "give them in pairs" "$dir/err"
printf '1 2 3\n' > "$dir/x.txt"
if "$trimo" eval bias "$dir/x.txt" "$dir/m.txt" --quiet 2> "$dir/err"; then
  echo "eval bias took a file that is not KERAAL's" >&2; exit 1
fi
grep -q "x.txt:1: 3 numbers: not a KERAAL file" "$dir/err"
