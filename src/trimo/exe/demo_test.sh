#!/usr/bin/env bash
# `trimo demo` end to end, short: four client processes, wand calibration,
# live fusion, exports; the summary's numbers against the ground truth
# within what the error model allows, and no process left behind. Under
# the sanitizers (TRIMO_SANITIZED) the clients render their depth frames
# several times slower than real time, the wand session is sparse and the
# floor marks can be missed, so there only the run, its outputs and the
# clock sync are checked; the release build checks the accuracy.
set -euo pipefail
trimo="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Exit 3: done, but the floor marks were missed (only allowed under the
# sanitizers, below).
status=0
# In a session of its own, so that its clients are told from any other
# demo's on the machine by their session id (the demo's process id).
setsid --wait bash -c 'echo $$ > "$1/session"; shift; exec "$@"' _ "$dir" \
  timeout 300 "$trimo" demo --seconds 6 --calibration-seconds 18 --no-viewer \
  --out "$dir/out" --json > "$dir/summary.json" 2> "$dir/demo.err" || status=$?
if [ "$status" -ne 0 ] && { [ "$status" -ne 3 ] || [ -z "${TRIMO_SANITIZED:-}" ]; }; then
  echo "demo failed ($status): $(tail -20 "$dir/demo.err")" >&2; exit 1
fi
# The demo's steps and progress are for stdout (here left to the JSON),
# never repeated in the log.
if grep -E "calibrating: the wand|wand positions \(view covered\)|fused frames$" "$dir/demo.err"; then
  echo "the demo's progress was written to the log as well" >&2; exit 1
fi
DEMO_STATUS=$status python3 - "$dir/summary.json" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
for key in ["sensors", "sync_p99_ms", "calibration_rms_m", "mean_mae_m",
            "joints", "outputs"]:
    assert key in s, key
assert len(s["sensors"]) == 4, s["sensors"]
# The thesis's clock target is 2 ms; trimo's is 0.2 ms p99 on loopback.
assert s["sync_p99_ms"] < 2.0, s["sync_p99_ms"]
# Wand detections carry a few mm of noise: residuals of a few mm.
assert 0.001 < s["calibration_rms_m"] < 0.02, s["calibration_rms_m"]
# Whether the world frame is the floor marks', said in the JSON (and the
# poses below are only that close when it is).
assert isinstance(s["floor_marks_found"], bool), s
# The exit status says the same: 3 when the marks were missed.
assert s["floor_marks_found"] == (os.environ["DEMO_STATUS"] == "0"), s
if not os.environ.get("TRIMO_SANITIZED"):
    assert s["floor_marks_found"], s["calibration_world_frame"]
    for sensor in s["sensors"]:
        assert sensor["pose_error_m"] < 0.03, sensor
        assert sensor["pose_error_deg"] < 1.0, sensor
    # Offline fusion of this walk with true poses gives about 7 cm.
    assert s["mean_mae_m"] < 0.15, s["mean_mae_m"]
# Left and right the right way round: a mirrored skeleton puts the sided
# joints a shoulder's width off, tens of centimetres. Under the sanitizers
# the clients render too slowly for a reliable calibration (as above): a
# session whose floor marks were missed is metres off as a whole, where
# left and right cannot be told from the truth.
lr = s["left_right"]
for key in ["mae_m", "mirrored_mae_m", "mirrored_share", "switches"]:
    assert key in lr, lr
if not os.environ.get("TRIMO_SANITIZED"):
    assert lr["mirrored_share"] < 0.05, lr
    assert lr["mirrored_mae_m"] > 3 * lr["mae_m"], lr
assert len(s["joints"]) == 25 and all("mae_m" in j for j in s["joints"].values())
for kind in ["recording", "calibration", "trc", "csv", "json", "bvh"]:
    path = s["outputs"][kind]
    assert os.path.getsize(path) > 0, path
print("demo: MAE %.1f cm, sync p99 %.3f ms, calibration %.1f mm"
      % (100 * s["mean_mae_m"], s["sync_p99_ms"], 1000 * s["calibration_rms_m"]))
PY
"$trimo" info "$dir/out/session.trc" > /dev/null
# The recording says which world frame its poses are in, as the summary
# does; fused again with the calibration file, so does the result.
"$trimo" info --json "$dir/out/session.trec" > "$dir/info.json"
"$trimo" info "$dir/out/session.bvh" > /dev/null
# The recording fused again offline gives what the live session fused,
# frame for frame: as recorded (the poses the session set), and with the
# calibration file the demo wrote (the same poses, from the file).
"$trimo" fuse "$dir/out/session.trec" --out "$dir/refused.trec" --json \
  > "$dir/refused.json" 2>/dev/null
"$trimo" fuse "$dir/out/session.trec" --calibration "$dir/out/calibration.json" \
  --out "$dir/refused-cal.trec" --json > "$dir/refused-cal.json" 2>/dev/null
"$trimo" info --json "$dir/refused-cal.trec" > "$dir/info-refused.json"
python3 - "$dir/summary.json" "$dir/info.json" "$dir/info-refused.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for path in sys.argv[2:]:
    info = json.load(open(path))
    assert info["world_frame"] == s["world_frame"], (path, info, s["world_frame"])
    # The simulated clients' frames carried the truth; fused again, the
    # result holds it as truth frames.
    assert info["has_ground_truth"] is True, (path, info)
    assert info["world_frame_description"] == s["calibration_world_frame"], info
PY
python3 - "$dir/summary.json" "$dir/refused.json" "$dir/refused-cal.json" <<'PY'
import json, os, sys
live = json.load(open(sys.argv[1]))
for path in sys.argv[2:]:
    r = json.load(open(path))
    # The simulated clients sent the truth of each capture instant: the
    # recording is scored as the demo scored it live (the truth there
    # exact at each instant, here interpolated between capture instants
    # 8 ms apart: well under a millimetre on a walk). Under the sanitizers
    # the clients render their depth frames slowly and capture instants
    # can be 100 ms apart: a hand swinging at 1 Hz is then interpolated
    # up to about 1.5 cm off its path, a few mm over all joints.
    tolerance = 0.01 if os.environ.get("TRIMO_SANITIZED") else 0.002
    assert r["has_ground_truth"] is True, r
    assert r["live_session"] is True, r
    assert r["live_frames"] > 100, r
    assert r["fused_frames"] == r["live_frames"], r
    assert r["live_frames_matched"] == r["live_frames"], r
    assert r["live_max_difference_m"] <= 1e-9, r
    assert abs(r["mae_m"] - live["mean_mae_m"]) < tolerance, (
        r["mae_m"], live["mean_mae_m"], live["fused_frames"], r)
PY
# The clients ended with the demo.
if pgrep -s "$(cat "$dir/session")" -f "trimo client --server" > /dev/null; then
  echo "client processes left behind" >&2; exit 1
fi
