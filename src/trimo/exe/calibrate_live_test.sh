#!/usr/bin/env bash
# End to end: live `trimo calibrate` with four simulated clients (thesis4)
# that find the wand in their depth frames: the floor marks, then waving. The calibration file is written and its
# poses are near the simulated truth; progress is on stdout once per update
# (a line each, since stdout is a file here), never in the log on stderr;
# --json leaves stdout to the result.
set -euo pipefail
trimo="$1"
source "$(dirname "$0")/test_server.sh"

timeout 90 "$trimo" calibrate --port 0 --bind 127.0.0.1 --token live \
  --clients 4 --seconds 20 --out "$dir/calibration.json" \
  > "$dir/calibrate.out" 2> "$dir/calibrate.err" &
server_pid=$!
wait_listening "$dir/calibrate.err"
for sensor in 0 1 2 3; do
  "$trimo" client --server "127.0.0.1:$port" --token live --source sim \
    --rig thesis4 --sensor "$sensor" --seconds 60 --no-reconnect \
    > /dev/null 2> "$dir/client-$sensor.err" &
  pids+=($!)
done
wait "$server_pid" || { echo "calibrate failed:"; cat "$dir/calibrate.out" "$dir/calibrate.err"; exit 1; } >&2
server_pid=""

out="$dir/calibrate.out"
# Whatever check fails below, show what calibrate printed.
trap 'echo "calibrate live test failed at line $LINENO; its output:" >&2; cat "$out" "$dir/calibrate.err" >&2' ERR
grep -q "^waving the wand for 20 s$" "$out"
grep -q "^solving$" "$out"
grep -q "written to $dir/calibration.json" "$out"
grep -q "floor marks at .* origin, +x, +z" "$out"
updates=$(grep -c "sensor 1: [0-9]* positions" "$out" || true)
[ "$updates" -ge 4 ] || { echo "only $updates progress lines:" >&2; cat "$out" >&2; exit 1; }
if grep -q "positions" "$dir/calibrate.err"; then
  echo "progress also in the log:" >&2; cat "$dir/calibrate.err" >&2; exit 1
fi
# No line printed twice in a row (a progress line repeated in the log or
# on stdout).
if [ -n "$(uniq -d "$out")" ]; then
  echo "repeated lines:" >&2; uniq -d "$out" >&2; exit 1
fi
python3 - "$dir/calibration.json" "$out" <<'PY'
import json, re, sys
c = json.load(open(sys.argv[1]))
assert len(c["sensors"]) == 4, c["sensors"]
errors = [(float(mm), float(deg)) for mm, deg in re.findall(
    r"against the simulator's truth ([0-9.]+) mm, ([0-9.]+) deg", open(sys.argv[2]).read())]
assert len(errors) == 4, errors
# Twice the calibration's targets (5 mm, 0.3 deg, met by `trimo eval sweep`
# at 15 depth frames a second): the clients render here at 5-15 a second
# (a sixth of the positions under the sanitizers), with a person walking
# through the waving; 1.4-6.6 mm and 0.03-0.16 deg measured.
for mm, deg in errors:
    assert mm < 10 and deg < 0.6, errors
print(f"live calibration of 4 sensors: {errors}")
PY
echo "calibrate live test passed"
