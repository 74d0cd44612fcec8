#!/usr/bin/env bash
# End to end: a session of simulated Azure Kinects written out as each
# sensor's body-tracking JSON, NTU and body CSV, then `trimo import
# --calibrate --fuse` on each:
# one recording, clocks from the motion within a third of a frame of the
# simulator's, a calibration and a fused recording; and bad input refused
# with exit 2, naming the file, leaving nothing behind.
set -euo pipefail
trimo="$1"
data="$2"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

cat > "$dir/walk.json" <<JSON
{"seconds": 30, "seed": 7, "rig": "thesis4", "sensor_model": "azure_kinect",
 "people": [{"motion": "$data/mocap/cmu/131_01.bvh", "enter_s": 2, "leave_s": 25}]}
JSON
"$trimo" simulate --scenario "$dir/walk.json" --out "$dir/sim.trec" --quiet > /dev/null
"$trimo" info --json "$dir/sim.trec" > "$dir/sim-info.json"
for f in k4abt-json ntu sensor-csv; do
  "$trimo" export "$dir/sim.trec" --format "$f" --out "$dir/$f" --quiet > /dev/null
done
"$trimo" import "$dir"/k4abt-json/sensor*.json --out "$dir/k.trec" --calibrate --fuse \
  --json > "$dir/k.json"
"$trimo" import "$dir"/ntu/sensor*.skeleton --out "$dir/n.trec" --json --quiet > "$dir/n.json"
"$trimo" import "$dir"/sensor-csv/sensor*.csv --out "$dir/c.trec" --json --quiet > "$dir/c.json"
test -s "$dir/k.calibration.json"
test -s "$dir/k.fused.trec"
"$trimo" info --json "$dir/k.fused.trec" > "$dir/fused-info.json"
# The report of the fused session, with how well the views agree from the
# imported frames and the calibration.
"$trimo" report "$dir/k.fused.trec" --views "$dir/k.trec" \
  --calibration "$dir/k.calibration.json" --out "$dir/k.html" --json --quiet \
  > "$dir/report.json"
grep -q "How well the views agree" "$dir/k.html"
python3 - "$dir" <<'PY'
import json, os, sys
d = sys.argv[1]
sim = json.load(open(os.path.join(d, "sim-info.json")))
# The simulator's clocks: t_client = offset + t_true (drift aside), so the
# offset of sensor k to sensor 1 is offset_1 - offset_k.
truth = {s["id"]: s["clock_offset_s"] for s in sim["sensors"]}
assert all(s["model"] == "sim_azure_kinect" for s in sim["sensors"]), sim
for name in ("k", "c"):
    s = json.load(open(os.path.join(d, name + ".json")))
    assert len(s["sensors"]) == 4, s
    for sensor in s["sensors"][1:]:
        assert sensor["clock"] == "motion", sensor
        want = truth[1] - truth[sensor["sensor_id"]]
        assert abs(sensor["offset_s"] - want) < 0.010, (name, sensor, want)
k = json.load(open(os.path.join(d, "k.json")))
assert k["sensors"][0]["format"] == "k4abt_json"
assert len(k["calibration"]["sensors"]) == 4, k["calibration"]
# 30 s at 30 Hz, the walker in view about 23 s of it.
assert k["fused"]["fused_frames"] > 500, k["fused"]
# How well the views agree after the calibration from people: every pair
# of the 4 sensors, and the calibration (which minimises these distances)
# within 1.1 times of what each pair's own best rigid fit leaves.
assert len(k["views"]) == 6, k["views"]
for v in k["views"]:
    assert 0 < v["fit_median_m"] <= v["fit_p90_m"], v
assert k["views_worst_ratio"] <= 1.1, k["views_worst_ratio"]
n = json.load(open(os.path.join(d, "n.json")))
assert n["sensors"][0]["format"] == "ntu_skeleton"
report = json.load(open(os.path.join(d, "report.json")))
assert len(report["views"]) == 6, report
assert report["views_worst_ratio"] == k["views_worst_ratio"], (report, k)
info = json.load(open(os.path.join(d, "fused-info.json")))
assert info["messages"]["fused_frame"] > 500, info["messages"]
PY
expect_refused() {  # expect_refused WHAT_IN_THE_MESSAGE ARGS...
  local want="$1"; shift
  set +e
  "$trimo" import "$@" 2> "$dir/err" > /dev/null
  local rc=$?
  set -e
  if [ "$rc" -ne 2 ]; then echo "import $* exited $rc, not 2" >&2; cat "$dir/err" >&2; exit 1; fi
  grep -q -- "$want" "$dir/err" || { echo "no '$want' in:" >&2; cat "$dir/err" >&2; exit 1; }
}
printf 'hello\n' > "$dir/garbage.txt"
head -c 4000 "$dir/k4abt-json/sensor2.json" > "$dir/cut.json"
expect_refused "garbage.txt: not a format trimo imports" \
  "$dir/k4abt-json/sensor1.json" "$dir/garbage.txt" --out "$dir/x.trec"
expect_refused "cut.json: not valid JSON" \
  "$dir/k4abt-json/sensor1.json" "$dir/cut.json" --out "$dir/x.trec"
expect_refused "of one device" \
  "$dir/k4abt-json/sensor1.json" "$dir/k4abt-json/sensor1.json" --out "$dir/x.trec"
expect_refused "exists" "$dir/k4abt-json/sensor1.json" --out "$dir/k.trec"
expect_refused "--fuse needs --calibrate" "$dir/k4abt-json/sensor1.json" \
  --out "$dir/x.trec" --fuse
expect_refused "--csv-units cm: expected m or mm" "$dir/sensor-csv/sensor1.csv" \
  --out "$dir/x.trec" --csv-units cm
expect_refused "--offset 2:x: expected N:SECONDS" "$dir/sensor-csv/sensor1.csv" \
  "$dir/sensor-csv/sensor2.csv" --out "$dir/x.trec" --offset 2:x
# An offset given is taken as it is.
"$trimo" import "$dir"/sensor-csv/sensor1.csv "$dir"/sensor-csv/sensor2.csv \
  --out "$dir/g.trec" --offset 2:-0.5 --json --quiet > "$dir/g.json"
python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['sensors'][1]; \
assert s['clock'] == 'given' and s['offset_s'] == -0.5, s" "$dir/g.json"
test ! -e "$dir/x.trec"
test ! -e "$dir/x.trec.part"
# An imported recording has no poses: fusing it needs a calibration.
set +e
"$trimo" fuse "$dir/n.trec" --out "$dir/nf.trec" 2> "$dir/err"
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "no sensor poses" "$dir/err"
echo "import: ok"
