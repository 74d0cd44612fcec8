#!/usr/bin/env bash
# A body frame stamped far in the future by a client with the token (one
# frame at +1000 s from a stdin client) is recorded, not fused, and
# counted for its client; the other sensor's frames go on being fused.
# Before, the one frame moved the fusion's clock 1000 s on and every
# later frame of every sensor was dropped as too old. After a 2.5 s pause,
# seven frames stamped 2 s before they are sent are dropped by the
# fusion (too late), one stamped before the one before it is counted as
# going backwards (and not fused), and the
# server's report counts them for the stdin client, which leaves before
# the end (it reported 0 for every client that had left).
set -euo pipefail
trimo="$1"
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
# Sensor 1 simulated (its own true pose); sensor 2 fed on stdin, placed by
# a calibration file.
cat > "$dir/cal.json" <<'JSON'
{"format": "trimo-calibration", "version": 2, "method": "wand",
 "world_frame": "reference-sensor",
 "sensors": [{"sensor_id": 2,
   "world_from_sensor": {"rotation_wxyz": [1, 0, 0, 0], "translation_m": [0, 1, -3]},
   "intrinsics": {"fx": 365, "fy": 365, "cx": 256, "cy": 212, "width": 512, "height": 424}}]}
JSON
start_server "$dir" --token t --calibration "$dir/cal.json" --seconds 15 --json \
  --record "$dir/s.trec"
"$trimo" client --server "127.0.0.1:$port" --token t --source sim --rig thesis4 \
  --sensor 0 --seconds 11 > /dev/null 2>&1 &
pids+=($!)
# Frames every 33 ms for 6 s at the client's own arrival time, one of them
# (at 2 s) stamped 1000 s ahead on the client's clock (its steady clock,
# which reads as /proc/uptime).
python3 - > "$dir/frames.jsonl" <<'PY'
import json
uptime = float(open("/proc/uptime").read().split()[0])
joints = [[0.1 * (j % 5) - 0.2, 0.8 - 0.05 * j, 2.5, 2] for j in range(25)]
for i in range(180):
    frame = {"bodies": [{"tracking_id": 1, "joints": joints}]}
    if i == 60:
        frame["t_s"] = uptime + 1000
    if 95 <= i <= 101:
        frame["late"] = True  # stamped 2 s before it is sent (below)
    if i == 102:
        frame["back"] = True  # stamped before frame 101
    print(json.dumps(frame))
PY
python3 - "$dir/frames.jsonl" <<'PY' | "$trimo" client --server "127.0.0.1:$port" --token t \
  --source stdin --sensor-id 2 > /dev/null 2> "$dir/stdin.err" &
import json, sys, time
time.sleep(1.0)
stamped = 0
for i, line in enumerate(open(sys.argv[1])):
    if i == 95:
        time.sleep(2.5)  # so that the late frames come after frame 94
    if '"late"' in line or '"back"' in line:
        frame = json.loads(line)
        # The client's steady clock is CLOCK_MONOTONIC.
        stamped = (time.monotonic() - 2.0) if "late" in frame else stamped - 0.01
        frame.pop("late", None)
        frame.pop("back", None)
        frame["t_s"] = stamped
        line = json.dumps(frame) + "\n"
    sys.stdout.write(line)
    sys.stdout.flush()
    time.sleep(1 / 30)
PY
pids+=($!)
wait "$server_pid"
server_pid=""
grep -q "is not fused (1 so far)" "$dir/server.err" ||
  { echo "no warning for the untimely frame: $(cat "$dir/server.err")" >&2; exit 1; }
python3 - "$dir/server.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
by_sensor = {c["sensor_id"]: c for c in r["clients"]}
assert by_sensor[2]["untimely_frames"] == 1, by_sensor[2]
# Most of its 180 frames, well past the bad one (the 61st), even on a
# loaded machine.
assert by_sensor[2]["body_frames"] >= 100, by_sensor[2]
# The simulated sensor streams for 11 s; fused at 30 Hz throughout (the
# stdin sensor's frames are fused with it once its clock is known).
assert r["fused_frames"] >= 150, r["fused_frames"]
assert by_sensor[1]["dropped_frames"] <= 5, by_sensor[1]
assert by_sensor[2]["closed_because"], by_sensor[2]
assert by_sensor[2]["backwards_frames"] == 1, by_sensor[2]
# The seven late ones, and under load a few more around the pause.
assert 7 <= by_sensor[2]["dropped_frames"] <= 30, by_sensor[2]
PY
echo "untimely frame test passed"
