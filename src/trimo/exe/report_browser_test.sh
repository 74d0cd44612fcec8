#!/usr/bin/env bash
# `trimo report` of a simulated walk in headless Chromium: the page opens
# from disk and fetches nothing, its six plots (hip, knee and ankle over
# the gait cycle; three angles over time) are drawn (web/test/
# report_test.mjs; a screenshot in the build's test-artifacts folder), and
# its gait matches the true joints' within the targets of docs/accuracy.md.
# A person standing still gets a report without a gait, and says why. A
# live session's report gives each sensor's clock from its recorded
# time-sync exchanges and its frames' capture-to-arrival latency.
set -euo pipefail
trimo="$1"
source_dir="$2"
artifacts="$3"
if [ ! -x /usr/bin/chromium ] || [ ! -d "$source_dir/web/node_modules/playwright-core" ]; then
  echo "chromium or playwright-core missing: run scripts/install-deps.sh" >&2
  exit 1
fi
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
"$trimo" simulate --motion "$source_dir/data/mocap/cmu/35_01.amc" --rig thesis4 \
  --seconds 20 --out "$dir/walk.trec" --quiet > /dev/null
"$trimo" fuse "$dir/walk.trec" --method trimo --out "$dir/fused.trec" --quiet > /dev/null
"$trimo" report "$dir/fused.trec" --out "$dir/report.html" --json --quiet > "$dir/report.json"
python3 - "$dir/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
g = r["gait"]
# A walk of 20 s at about 110 steps a minute, half of it forward (the clip
# plays back and forth, and walking backward is not walking): some 6-8
# strides, steps of 0.5-0.8 m.
assert g["strides"] >= 5, g
assert 90 < g["cadence_steps_per_min"] < 130, g
assert 0.4 < g["step_length_m"] < 0.9, g
assert 0.5 < g["stance_share"] < 0.75, g
assert r["fused_mae_m"] < 0.1, r
# Fused with the simulated sensors' true poses: the simulated room's frame.
assert r["world_frame"] == "simulator", r
PY
mkdir -p "$artifacts"
(cd "$source_dir/web" && timeout 60 node test/report_test.mjs "$dir/report.html" 6 \
  "$artifacts/report.png")

"$trimo" simulate --motion static --rig thesis4 --seconds 5 --out "$dir/still.trec" \
  --quiet > /dev/null
"$trimo" fuse "$dir/still.trec" --method trimo --out "$dir/still-fused.trec" --quiet > /dev/null
"$trimo" report "$dir/still-fused.trec" --out "$dir/still.html" --quiet > "$dir/still.out"
grep -q "no gait" "$dir/still.out" || { cat "$dir/still.out" >&2; exit 1; }
grep -q "No gait: gait: 0 strides" "$dir/still.html" || {
  echo "the standing report does not say why it has no gait" >&2; exit 1; }

start_server "$dir" --token rep --seconds 8 --record "$dir/live.trec"
for i in 1 2; do
  "$trimo" client --server "127.0.0.1:$port" --token rep --sensor "$i" \
    --seconds 6 > /dev/null 2>&1 &
  pids+=($!)
done
wait "$server_pid" || true
server_pid=""
"$trimo" report "$dir/live.trec" --out "$dir/live.html" --quiet > /dev/null
python3 - "$dir/live.html" <<'PY'
import re, sys
html = open(sys.argv[1]).read()
# No calibration: the server placed the simulated clients by their true
# poses, and says so.
assert "<th>world frame</th><td>simulator: " in html, "no world frame row"
rows = re.findall(r"<tr><td>(\d+)</td>(.*?)</tr>", html)
assert len(rows) == 2, rows
for sensor, cells in rows:
    c = re.findall(r"<td>(.*?)</td>", cells)
    # frames, rate, position, pose errors, clock offset, drift, bound,
    # latency
    assert int(c[0]) > 100, c
    offset, bound = float(c[5]), float(c[7])
    # Loopback: the clock known to well under a millisecond; capture to
    # arrival a few milliseconds.
    assert bound < 1.0, c
    p50 = float(c[8].split("/")[0])
    assert 0 <= p50 < 20, c
print("live report: 2 sensors with their clocks and latencies")
PY
