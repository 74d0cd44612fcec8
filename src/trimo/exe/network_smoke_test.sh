#!/usr/bin/env bash
# End to end over TCP on loopback: a server and four simulated clients;
# a wrong token, an old protocol version and malformed bytes are each
# refused with their error while the others carry on; the recording holds
# every client's frames.
set -euo pipefail
trimo="$1"
clients="${2:-4}"
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"

start_server "$dir" --token secret --record "$dir/session.trec" \
  --seconds 12 --json

# The last client is killed after a second and started again: it must
# rejoin, and nobody else may lose a frame.
victim=$((clients - 1))
for i in $(seq 0 $((clients - 2))); do
  timeout 30 "$trimo" client --server "127.0.0.1:$port" --token secret --rig "ring$clients" --sensor "$i" \
    --seconds 2 --json > "$dir/client$i.json" 2> "$dir/client$i.err" &
  pids+=($!)
done

# (Not under `timeout`: the kill must reach the client itself.)
"$trimo" client --server "127.0.0.1:$port" --token secret --rig "ring$clients" --sensor "$victim" \
  --seconds 10 > /dev/null 2>&1 &
victim_pid=$!
# Kill it once the server has accepted it and it has streamed a little.
for _ in $(seq 1 200); do
  grep -q "is sensor $clients " "$dir/server.err" && break
  sleep 0.05
done
grep -q "is sensor $clients " "$dir/server.err" || { echo "victim never joined" >&2; exit 1; }
sleep 0.5
kill -9 "$victim_pid" 2>/dev/null || true
wait "$victim_pid" 2>/dev/null || true
sleep 0.3
timeout 30 "$trimo" client --server "127.0.0.1:$port" --token secret --rig "ring$clients" --sensor "$victim" \
  --seconds 2 --json > "$dir/client$victim.json" 2> "$dir/client$victim.err" &
pids+=($!)

expect_refusal() {  # expect_refusal "message part" client options...
  local want="$1"; shift
  set +e
  timeout 30 "$trimo" client --server "127.0.0.1:$port" --seconds 1 "$@" > /dev/null 2> "$dir/refused.err"
  local rc=$?
  set -e
  [ "$rc" -eq 2 ] || { echo "expected exit 2, got $rc: $(cat "$dir/refused.err")" >&2; exit 1; }
  grep -q -- "$want" "$dir/refused.err" || { echo "expected '$want' in $(cat "$dir/refused.err")" >&2; exit 1; }
}
expect_refusal "BAD_TOKEN" --token wrong --sensor 0
expect_refusal "WRONG_PROTOCOL_VERSION" --token secret --sensor 0 --protocol-version 0

# Garbage bytes: the server answers with an Error and closes.
python3 - "$port" <<'PY'
import socket, sys
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])), timeout=5)
s.sendall(b"\x05\x00\x00\x00hello")
reply = s.recv(4096)
assert b"not a valid trimo.wire.Envelope" in reply, reply
# And a length far above the maximum, on a fresh connection.
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])), timeout=5)
s.sendall(b"\xff\xff\xff\x7f")
reply = s.recv(4096)
assert b"more than the maximum" in reply, reply
PY

for pid in "${pids[@]}"; do wait "$pid"; done

# SIGINT ends a client cleanly (exit 0), once it has joined again.
"$trimo" client --server "127.0.0.1:$port" --token secret --rig "ring$clients" --sensor 0 \
  --seconds 20 > "$dir/interrupted.out" 2>&1 &
interrupted_pid=$!
for _ in $(seq 1 200); do
  [ "$(grep -c "is sensor 1 " "$dir/server.err")" -ge 2 ] && break
  sleep 0.05
done
sleep 0.3
kill -INT "$interrupted_pid"
wait "$interrupted_pid" || { echo "an interrupted client did not exit 0: $(cat "$dir/interrupted.out")" >&2; exit 1; }
grep -q "sent [0-9]* body frames" "$dir/interrupted.out"

wait "$server_pid"
server_pid=""

"$trimo" info --json "$dir/session.trec" > "$dir/info.json"
python3 - "$dir" "$clients" <<'PY'
import json, os, sys
d, n = sys.argv[1], int(sys.argv[2])
info = json.load(open(os.path.join(d, "info.json")))
assert len(info["sensors"]) == n, info["sensors"]
victim = n  # sensor ids are 1-based: the last one
for s in info["sensors"]:
    if s["id"] == 1:
        # 2 s, then a little more before the interrupt.
        assert 55 <= s["frames"] <= 100, s
    elif s["id"] == victim:
        # Some frames before the kill, then 2 s after the restart.
        assert 55 <= s["frames"] <= 100, s
    else:
        # 2 s at 30 Hz, a few dropped by the simulated sensor.
        assert 50 <= s["frames"] <= 61, s
assert info["messages"]["handshake"] == n + 2, info["messages"]
assert info["messages"]["time_sync_reply"] >= 10 * n, info["messages"]
for i in range(n):
    c = json.load(open(os.path.join(d, "client%d.json" % i)))
    assert c["frames_sent"] >= 50, c
server = json.load(open(os.path.join(d, "server.json")))
# Refused peers are listed apart from the sensors.
reasons = [c["closed_because"] for c in server["refused"]]
assert all(c["sensor_id"] >= 1 for c in server["clients"]), server["clients"]
assert any("wrong token" in r for r in reasons), reasons
assert any("protocol version 0 refused" in r for r in reasons), reasons
assert any("not a valid" in r for r in reasons), reasons
PY
echo "network smoke test passed with $clients clients"
