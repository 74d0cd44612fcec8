#!/usr/bin/env bash
# End to end: live `trimo calibrate` with four simulated clients (thesis4)
# whose user waves the wand without first setting it on the floor marks,
# while a person walks.
# - A user who sets the wand on them when asked: the session waves on,
#   says what to do, asks, and finds them.
# - A user who never does: the calibration is not left in a camera's
#   space. The floor the clients' depth images show levels it, the JSON
#   and the exit status (3) say the marks were not found, and the frame is
#   within the fallback's targets of the truth (1.5 degrees, 20 cm). With
#   --require-floor-marks the same session fails, writes nothing and says
#   how to mark the floor.
set -euo pipefail
trimo="$1"
source "$(dirname "$0")/test_server.sh"

# calibrate_session NAME MARKS ARGS...: one session whose users set the
# floor marks as MARKS says (trimo client --floor-marks), its stdout in
# $dir/NAME.out, its stderr in $dir/NAME.err, its exit status in $status.
calibrate_session() {
  local name="$1" marks="$2"; shift 2
  timeout 90 "$trimo" calibrate --port 0 --bind 127.0.0.1 --token live \
    --clients 4 --seconds 15 --max-seconds 30 "$@" \
    > "$dir/$name.out" 2> "$dir/$name.err" &
  server_pid=$!
  wait_listening "$dir/$name.err"
  pids=()
  for sensor in 0 1 2 3; do
    "$trimo" client --server "127.0.0.1:$port" --token live --source sim \
      --rig thesis4 --sensor "$sensor" --seconds 60 --no-reconnect \
      --floor-marks "$marks" > /dev/null 2> "$dir/$name-client-$sensor.err" &
    pids+=($!)
  done
  status=0
  wait "$server_pid" || status=$?
  server_pid=""
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
}

# Under the sanitizers the clients find the wand several times slower, too
# slowly for the marks asked for to come within the limit: the sessions
# below still send the request (and the users ignore it).
if [ -z "${TRIMO_SANITIZED:-}" ]; then
calibrate_session asked asked --out "$dir/asked.calibration.json"
out="$dir/asked.out"
[ "$status" -eq 0 ] || { echo "calibrate failed ($status):"; cat "$out" "$dir/asked.err"; exit 1; } >&2
trap 'echo "calibrate without floor marks test failed at line $LINENO; its output:" >&2; cat "$out" >&2' ERR
grep -q "waving on .*floor marks are not found yet.*hold the wand's tip still on the floor at the origin, then 1 m along +x" "$out"
grep -q "floor marks at .* origin, +x, +z" "$out"
python3 - "$out" <<'PY'
import re, sys
m = re.search(r"world frame against the simulator's truth: up ([0-9.]+) deg "
              r"off, origin ([0-9]+) mm off", open(sys.argv[1]).read())
assert m, "no world frame against the truth"
tilt, origin = float(m.group(1)), float(m.group(2))
assert tilt < 0.5 and origin < 50, (tilt, origin)
print(f"floor marks found when asked: up {tilt:.2f} deg off, origin {origin:.0f} mm off")
PY
trap - ERR
fi

calibrate_session levelled never --out "$dir/levelled.calibration.json" --json
[ "$status" -eq 3 ] || { echo "calibrate without floor marks exited $status, not 3:"; cat "$dir/levelled.out" "$dir/levelled.err"; exit 1; } >&2
python3 - "$dir/levelled.out" "$dir/levelled.calibration.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["floor_marks_found"] is False, j
assert j["world_frame"] == "floor-plane", j
assert "the floor in the depth images of sensors" in j["world_frame_description"], j
assert j["world_frame_tilt_deg"] < 1.5, j
assert j["world_frame_origin_m"] < 0.2, j
f = json.load(open(sys.argv[2]))
assert f["world_frame"] == "floor-plane", f
print(f"levelled by the floor: up {j['world_frame_tilt_deg']:.2f} deg off, "
      f"origin {1000 * j['world_frame_origin_m']:.0f} mm off")
PY

calibrate_session refused never --out "$dir/refused.calibration.json" \
  --require-floor-marks
[ "$status" -ne 0 ] || { echo "--require-floor-marks accepted a session without them" >&2; exit 1; }
grep -q "floor marks were not found" "$dir/refused.out" "$dir/refused.err"
grep -q "1 m along +x" "$dir/refused.out" "$dir/refused.err"
[ ! -e "$dir/refused.calibration.json" ] || { echo "a refused calibration was written" >&2; exit 1; }
echo "calibrate without floor marks test passed"
