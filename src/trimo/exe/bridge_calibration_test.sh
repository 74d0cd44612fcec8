#!/usr/bin/env bash
# End to end: a wand calibration through bridges, as a lab with sensors
# trimo does not drive runs one. A simulated scene (the wand out of view,
# the floor marks, then waved; a person walking) is recorded with depth
# frames at 5 Hz (the server asks for as many), every sensor capturing at
# the same instants (as the server asks for frames at the same instants of
# its clock); each of
# its sensors is replayed live, once through examples/pipe_bridge.py into
# `trimo client --source pipe`, once through examples/python_client.py,
# neither of which finds the wand: `trimo calibrate` finds it in their
# depth frames. Every calibrated pose is within 5 mm and 0.3 degrees of
# the scene's truth, in the floor marks' frame.
#   bridge_calibration_test.sh TRIMO SOURCE_DIR [RIG] [pipe|python|both] [DEPTH_HZ]
# DEPTH_HZ: 5 (the default) or 10, 15, 30; each depth frame is 434 kB, so
# the recording holds RIG's sensors x 30 s x DEPTH_HZ of them (thesis4 at
# 5 Hz: 260 MB).
set -euo pipefail
trimo="$1"
source_dir="$2"
rig="${3:-thesis4}"
bridges="${4:-both}"
depth_hz="${5:-5}"
case "$depth_hz" in
  5|10|15|30) ;;
  *) echo "DEPTH_HZ must be 5, 10, 15 or 30, not '$depth_hz'" >&2; exit 2 ;;
esac
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
python_protocol "$source_dir"
py=/usr/bin/python3  # Debian's: it has python3-protobuf

cat > "$dir/scene.json" <<EOF
{"seconds": 30, "seed": 3, "rig": "$rig",
 "params": {"timing": {"triggered": true}},
 "wand": {"waved": true, "tip_centre": [0, 1.1, 0], "enter_s": 1.5,
          "floor_marks_at_s": 2.0, "leave_s": 29},
 "depth": {"every_n_frames": $((30 / depth_hz))}}
EOF
"$trimo" simulate --scenario "$dir/scene.json" --out "$dir/scene.trec" --quiet > /dev/null
sensors=$("$trimo" info --json "$dir/scene.trec" |
  "$py" -c 'import json, sys; print(" ".join(str(s["id"]) for s in json.load(sys.stdin)["sensors"]))')
count=$(echo "$sensors" | wc -w)

run_bridges() {
  local bridge="$1" out="$dir/$1"
  mkdir -p "$out"
  timeout 120 "$trimo" calibrate --port 0 --bind 127.0.0.1 --token bridge \
    --clients "$count" --seconds 20 --depth-rate "$depth_hz" --out "$out/calibration.json" \
    > "$out/calibrate.out" 2> "$out/calibrate.err" &
  server_pid=$!
  wait_listening "$out/calibrate.err"
  for s in $sensors; do
    if [ "$bridge" = pipe ]; then
      ( "$py" "$source_dir/examples/pipe_bridge.py" --pb "$dir" --recording "$dir/scene.trec" \
          --sensor "$s" --epoch-file "$out/epoch" 2> "$out/bridge-$s.err" |
        TRIMO_TOKEN=bridge "$trimo" client --source pipe --sensor-id "$s" \
          --server "127.0.0.1:$port" --no-reconnect > "$out/client-$s.out" 2> "$out/client-$s.err" ) &
    else
      "$py" "$source_dir/examples/python_client.py" --pb "$dir" --port "$port" --token bridge \
        --sensor "$s" --replay "$dir/scene.trec" --epoch-file "$out/epoch" \
        > "$out/client-$s.out" 2> "$out/client-$s.err" &
    fi
    pids+=($!)
  done
  # The scene starts once the server calibrates: its first second is the
  # room without the wand.
  for _ in $(seq 1 1200); do
    grep -q "^waving the wand" "$out/calibrate.out" && break
    kill -0 "$server_pid" 2> /dev/null || break
    sleep 0.05
  done
  grep -q "^waving the wand" "$out/calibrate.out" ||
    { echo "$bridge: calibration never started:"; cat "$out/calibrate.out" "$out/calibrate.err"; } >&2
  "$py" -c 'import time; print(time.monotonic_ns() + 100_000_000)' > "$out/epoch.tmp"
  mv "$out/epoch.tmp" "$out/epoch"
  wait "$server_pid" || { echo "$bridge: calibrate failed:"; cat "$out/calibrate.out" "$out/calibrate.err" "$out"/client-*.err; exit 1; } >&2
  server_pid=""
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null || true; done
  pids=()
  grep -q "found the wand in their depth frames\|server finds the wand in its depth frames" "$out/calibrate.err" ||
    { echo "$bridge: the server did not find the wand itself:"; cat "$out/calibrate.err"; exit 1; } >&2
  # Every pose against the scene's truth.
  "$py" - "$source_dir/examples" "$dir" "$dir/scene.trec" "$out/calibration.json" "$bridge" <<'PY'
import json, math, sys
sys.path[0:0] = [sys.argv[1], sys.argv[2]]
import trimo_pb2 as pb
from trimo_replay import read_entries

def quat_matrix(q):
    w, x, y, z = q.qw, q.qx, q.qy, q.qz
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]

truth = {}
for e in read_entries(sys.argv[3], pb):
    if e.WhichOneof("payload") == "sensor_truth":
        p = e.sensor_truth.world_from_sensor
        truth[e.sensor_truth.sensor_id] = (
            quat_matrix(p), [p.translation.x, p.translation.y, p.translation.z])
cal = json.load(open(sys.argv[4]))
assert cal["world_frame"] == "floor-marks", cal["world_frame"]
worst_mm = worst_deg = 0
for s in cal["sensors"]:
    m = s["world_from_sensor"]["matrix"]
    R, t = truth[s["sensor_id"]]
    dt = math.dist([m[i][3] for i in range(3)], t) * 1000
    # The angle of R_true^T R_calibrated.
    trace = sum(R[k][i] * m[k][i] for i in range(3) for k in range(3))
    deg = math.degrees(math.acos(max(-1.0, min(1.0, (trace - 1) / 2))))
    print("%s: sensor %d: %.1f mm, %.3f deg over %d observations"
          % (sys.argv[5], s["sensor_id"], dt, deg, s["observations"]))
    worst_mm, worst_deg = max(worst_mm, dt), max(worst_deg, deg)
assert len(cal["sensors"]) == len(truth), (len(cal["sensors"]), len(truth))
assert worst_mm < 5 and worst_deg < 0.3, (worst_mm, worst_deg)
PY
}

if [ "$bridges" = both ] || [ "$bridges" = pipe ]; then run_bridges pipe; fi
if [ "$bridges" = both ] || [ "$bridges" = python ]; then run_bridges python; fi
echo "bridge calibration test passed ($rig, $bridges, depth at $depth_hz Hz)"
