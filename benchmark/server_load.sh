#!/usr/bin/env bash
# Load on the capture server: CLIENTS simulated sensors (ring rig), each
# seeing PEOPLE people at 30 Hz, for SECONDS; prints the server's CPU use
# (share of one core, from /proc) and the latency of its live path from
# its own JSON report.
#   benchmark/server_load.sh [TRIMO] [CLIENTS] [PEOPLE] [SECONDS] [RATE_HZ]
# (RATE_HZ: the server's --rate, fused frames per second; 0 on arrival)
set -euo pipefail
trimo="${1:-build/trimo}"
clients="${2:-16}"
people="${3:-6}"
seconds="${4:-20}"
rate="${5:-30}"
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
"$trimo" server --port 0 --bind 127.0.0.1 --token load --seconds $((seconds + 6)) --rate "$rate" \
  --json > "$dir/server.json" 2> "$dir/server.err" &
server=$!
for _ in $(seq 1 100); do
  port=$(grep -o 'listening on 127.0.0.1:[0-9]*' "$dir/server.err" | cut -d: -f2 || true)
  [ -n "$port" ] && break
  sleep 0.05
done
for i in $(seq 0 $((clients - 1))); do
  "$trimo" client --server "127.0.0.1:$port" --token load --rig "ring$clients" \
    --sensor "$i" --people "$people" --seconds "$seconds" > /dev/null 2>&1 &
done
sleep 3
ticks=$(getconf CLK_TCK)
cpu0=$(awk '{print $14 + $15}' "/proc/$server/stat")
t0=$(date +%s.%N)
sleep $((seconds - 4))
cpu1=$(awk '{print $14 + $15}' "/proc/$server/stat")
t1=$(date +%s.%N)
wait "$server"
python3 - "$dir/server.json" "$cpu0" "$cpu1" "$t0" "$t1" "$ticks" "$clients" "$people" "$rate" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
cpu0, cpu1, t0, t1, ticks = map(float, sys.argv[2:7])
clients, people, rate = sys.argv[7], sys.argv[8], sys.argv[9]
share = (cpu1 - cpu0) / ticks / (t1 - t0)
frames = sum(c["body_frames"] for c in report["clients"])
lat = report["latency_p99_s"]
print("clients  people  fuse rate  body frames  fused frames  "
      "server CPU (one core)  arrival->fusion p99  arrival->fused p99  "
      "capture->fused p99")
print("%7s  %6s  %6s Hz  %11d  %12d  %20.1f %%  %16.3f ms  %15.3f ms  "
      "%15.3f ms" % (
    clients, people, rate, frames, report["fused_frames"], 100 * share,
    1000 * lat["arrival_to_handoff"], 1000 * lat["arrival_to_fused"], 1000 * lat["capture_to_fused"]))
PY
