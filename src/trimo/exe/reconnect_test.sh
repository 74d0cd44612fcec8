#!/usr/bin/env bash
# Heartbeats, timeouts and reconnection, with real processes on loopback:
# a client that handshakes and then goes silent is dropped by the server
# with a TIMEOUT error; a client whose server dies reconnects, with
# backoff, to the server started again on the same port, and streams on.
set -euo pipefail
trimo="$1"
source_dir="$2"
dir=$(mktemp -d)
server_pid=""
client_pid=""
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null || true
  [ -n "$client_pid" ] && kill "$client_pid" 2>/dev/null || true
  rm -rf "$dir"
}
trap cleanup EXIT
protoc --python_out="$dir" -I "$source_dir/src/trimo/protocol" "$source_dir/src/trimo/protocol/trimo.proto"

port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
serve() {  # serve NAME ARGS...: a server on $port in the background
  local name="$1"; shift
  timeout 60 "$trimo" server --port "$port" --bind 127.0.0.1 --token hb "$@" \
    > "$dir/$name.json" 2> "$dir/$name.err" &
  server_pid=$!
  for _ in $(seq 1 100); do
    grep -q "listening on" "$dir/$name.err" && return 0
    sleep 0.05
  done
  echo "server $name did not start: $(cat "$dir/$name.err")" >&2
  exit 1
}

serve first --seconds 30 --json
# A silent client: handshakes, then says nothing.
/usr/bin/python3 - "$dir" "$port" <<'PY' &
import socket, struct, sys, time
sys.path.insert(0, sys.argv[1])
import trimo_pb2 as pb
s = socket.create_connection(("127.0.0.1", int(sys.argv[2])), timeout=15)
e = pb.Envelope()
e.handshake.protocol_version = 1
e.handshake.token = "hb"
e.handshake.sensor_id = 42
data = e.SerializeToString()
s.sendall(struct.pack("<I", len(data)) + data)
got = b""
start = time.time()
while time.time() - start < 12:
    chunk = s.recv(65536)
    if not chunk:
        break
    got += chunk
assert b"nothing heard" in got, "no timeout error from the server"
elapsed = time.time() - start
assert 4 < elapsed < 9, elapsed
print("silent client dropped after %.1f s" % elapsed)
PY
silent_pid=$!

# The reconnecting client.
"$trimo" client --server "127.0.0.1:$port" --token hb --rig thesis4 --sensor 1 \
  --seconds 9 --connect-timeout 20 --json > "$dir/client.json" 2> "$dir/client.err" &
client_pid=$!
for _ in $(seq 1 100); do
  grep -q "is sensor 2 " "$dir/first.err" && break
  sleep 0.05
done
grep -q "is sensor 2 " "$dir/first.err" || { echo "client never joined" >&2; exit 1; }
wait "$silent_pid"
grep -q "client .* disconnected: nothing heard for 5.0 s" "$dir/first.err" || {
  echo "server did not log the timeout: $(cat "$dir/first.err")" >&2; exit 1; }
# The server dies without a goodbye (the server itself, not `timeout`).
pkill -9 -P "$server_pid" || true
kill -9 "$server_pid" 2>/dev/null || true  # `timeout` may be gone with its child
wait "$server_pid" 2>/dev/null || true
server_pid=""
sleep 1
serve second --seconds 12 --json
wait "$client_pid"
client_pid=""
wait "$server_pid" || true
server_pid=""
python3 - "$dir/client.json" "$dir/second.json" <<'PY'
import json, sys
client = json.load(open(sys.argv[1]))
assert client["connections"] >= 2, client
second = json.load(open(sys.argv[2]))
frames = [c["body_frames"] for c in second["clients"] if c["sensor_id"] == 2]
assert frames and frames[0] > 30, second["clients"]
print("reconnected: %d connections, %d frames to the second server"
      % (client["connections"], frames[0]))
PY
