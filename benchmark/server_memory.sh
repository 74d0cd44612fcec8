#!/usr/bin/env bash
# The capture server's memory over a long session: CLIENTS simulated
# sensors (ring rig), each seeing PEOPLE people at 30 Hz, for SECONDS; the
# server's resident set size (VmRSS, /proc) every STEP seconds, and its
# growth per 10 minutes by a least-squares line through the samples after
# the first minute (allocations of the first frames and clock bursts).
#   benchmark/server_memory.sh [TRIMO] [CLIENTS] [PEOPLE] [SECONDS] [STEP]
set -euo pipefail
trimo="${1:-build/trimo}"
clients="${2:-16}"
people="${3:-6}"
seconds="${4:-600}"
step="${5:-10}"
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
"$trimo" server --port 0 --bind 127.0.0.1 --token memory --seconds $((seconds + 10)) \
  > "$dir/server.out" 2> "$dir/server.err" &
server=$!
for _ in $(seq 1 100); do
  port=$(grep -o 'listening on 127.0.0.1:[0-9]*' "$dir/server.err" | cut -d: -f2 || true)
  [ -n "$port" ] && break
  sleep 0.05
done
for i in $(seq 0 $((clients - 1))); do
  "$trimo" client --server "127.0.0.1:$port" --token memory --rig "ring$clients" \
    --sensor "$i" --people "$people" --seconds "$seconds" > /dev/null 2>&1 &
done
: > "$dir/rss.txt"
start=$(date +%s.%N)
while kill -0 "$server" 2>/dev/null; do
  now=$(date +%s.%N)
  elapsed=$(python3 -c "print(f'{$now - $start:.1f}')")
  rss=$(awk '/VmRSS/ {print $2}' "/proc/$server/status" 2>/dev/null || true)
  [ -n "$rss" ] && echo "$elapsed $rss" >> "$dir/rss.txt"
  python3 -c "import sys; sys.exit(0 if $now - $start < $seconds else 1)" || break
  sleep "$step"
done
wait "$server" || true
python3 - "$dir/rss.txt" "$clients" "$people" <<'PY'
import sys
rows = [tuple(map(float, l.split())) for l in open(sys.argv[1]) if l.strip()]
print("clients  people  seconds  RSS first (MiB)  RSS at 60 s (MiB)  RSS last (MiB)  growth after 60 s (MiB / 10 min)")
late = [(t, r) for t, r in rows if t >= 60]
growth = 0.0
if len(late) >= 2:
    n = len(late)
    mt = sum(t for t, _ in late) / n
    mr = sum(r for _, r in late) / n
    slope = sum((t - mt) * (r - mr) for t, r in late) / sum((t - mt) ** 2 for t, _ in late)
    growth = slope * 600 / 1024
at60 = late[0][1] if late else rows[-1][1]
print("%7s  %6s  %7.0f  %15.1f  %17.1f  %14.1f  %32.2f" % (
    sys.argv[2], sys.argv[3], rows[-1][0], rows[0][1] / 1024, at60 / 1024,
    rows[-1][1] / 1024, growth))
PY
