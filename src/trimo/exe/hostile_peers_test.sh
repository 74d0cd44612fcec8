#!/usr/bin/env bash
# Peers that never become sensors, against a real server on loopback:
#  1. a server out of file descriptors (ulimit -n 40, a flood of 60
#     connections) says so in its log and takes a sensor again once the
#     flood is over (it used to stop accepting for good, silently);
#  2. 200 connections that each start a 4 MiB frame before any handshake,
#     and 140 viewer WebSockets that each start a 15 MiB message, leave
#     the server under 256 MiB (it reached 942 MiB and 2 GiB);
#  3. wrong tokens are answered after a second each and logged in
#     summary; the token comes from a file or TRIMO_TOKEN and is on no
#     command line;
#  4. a client whose server takes the connection but never answers the
#     handshake gives up after its connect timeout (it looped forever).
set -euo pipefail
trimo="$1"
source_dir="$2"
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
python_protocol "$source_dir"
printf 'file-token-%s\n' "$$" > "$dir/token"
chmod 600 "$dir/token"
token=$(head -1 "$dir/token")

# -- 1. Out of file descriptors.
bash -c 'ulimit -n 40; exec timeout 60 "$0" server --port 0 --bind 127.0.0.1 "$@"' \
  "$trimo" --token-file "$dir/token" --seconds 14 --json \
  > "$dir/server.json" 2> "$dir/server.err" &
server_pid=$!
wait_listening "$dir/server.err"
/usr/bin/python3 - "$port" <<'PY'
import socket, sys, time
port = int(sys.argv[1])
flood = [socket.create_connection(("127.0.0.1", port)) for _ in range(60)]
time.sleep(1.5)
for s in flood:
    s.close()
PY
grep -q "cannot accept connections: Too many open files" "$dir/server.err" ||
  { echo "no word of the exhausted descriptors: $(cat "$dir/server.err")" >&2; exit 1; }
sleep 1
# The token from the environment, not the command line.
TRIMO_TOKEN="$token" timeout 30 "$trimo" client --server "127.0.0.1:$port" \
  --rig thesis4 --sensor 0 --seconds 3 --json > "$dir/client.json" 2> "$dir/client.err" ||
  { echo "no sensor after the flood: $(cat "$dir/client.err")" >&2; exit 1; }
# Neither process had the token on its command line (ps shows it to all).
if grep -qa "$token" /proc/"$server_pid"/cmdline; then
  echo "the token is on the server's command line" >&2; exit 1
fi
wait "$server_pid"
server_pid=""
/usr/bin/python3 - "$dir/server.json" "$dir/client.json" <<'PY'
import json, sys
server, client = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert client["frames_sent"] >= 80, client
sensors = [c for c in server["clients"] if c["sensor_id"] == 1]
assert len(sensors) == 1 and sensors[0]["body_frames"] >= 80, server["clients"]
assert server["peers"]["accept_errors"] >= 1, server["peers"]
# Unauthenticated peers are counted, not listed as sensors.
assert all(c["sensor_id"] == 1 for c in server["clients"]), server["clients"]
assert len(server["refused"]) <= 32, len(server["refused"])
PY

# -- 2. Memory held for peers without the token; 3. wrong tokens.
start_server "$dir" --token-file "$dir/token" --seconds 30 --json --viewer-port 0
for _ in $(seq 1 100); do
  grep -q "viewer on" "$dir/server.err" && break
  sleep 0.05
done
viewer_port=$(grep -o 'viewer on http://127.0.0.1:[0-9]*' "$dir/server.err" | cut -d: -f3)
[ -n "$viewer_port" ] || { echo "no viewer on loopback: $(cat "$dir/server.err")" >&2; exit 1; }
/usr/bin/python3 - "$port" "$viewer_port" "$server_pid" "$dir" <<'PY'
import os, socket, struct, sys, threading, time
port, viewer_port, pid, d = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
sys.path.insert(0, d)
import trimo_pb2 as pb

def rss_mib(field):
    # The server is `timeout`'s child.
    for child in open("/proc/%s/task/%s/children" % (pid, pid)).read().split():
        for line in open("/proc/%s/status" % child):
            if line.startswith(field):
                return int(line.split()[1]) / 1024
    raise SystemExit("no server process under %s" % pid)

# 200 peers, each most of a 4 MiB frame before any handshake.
chunk = b"\0" * (1 << 20)
def big_frame(_):
    try:
        s = socket.create_connection(("127.0.0.1", port), timeout=10)
        s.sendall(struct.pack("<I", (4 << 20) - 16))
        for _ in range(3):
            s.sendall(chunk)
    except OSError:
        pass  # refused and closed, as it should be
threads = [threading.Thread(target=big_frame, args=(i,)) for i in range(200)]
for t in threads: t.start()
for t in threads: t.join()

# 140 WebSockets, each a 15 MiB message.
def big_ws(_):
    try:
        s = socket.create_connection(("127.0.0.1", viewer_port), timeout=10)
        s.sendall(("GET /ws HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\n"
                   "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                   "Sec-WebSocket-Version: 13\r\n\r\n" % viewer_port).encode())
        s.recv(4096)
        # A masked binary frame claiming 15 MiB, then some of it.
        s.sendall(bytes([0x82, 0xFF]) + struct.pack(">Q", 15 << 20) + b"\1\2\3\4")
        for _ in range(4):
            s.sendall(chunk)
    except OSError:
        pass
threads = [threading.Thread(target=big_ws, args=(i,)) for i in range(140)]
for t in threads: t.start()
for t in threads: t.join()
peak = rss_mib("VmHWM")
assert peak < 256, "server peaked at %.0f MiB" % peak

# Wrong tokens: 20 at once, each answered after about a second.
def wrong(results):
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    m = pb.Envelope()
    m.handshake.protocol_version = 1
    m.handshake.token = "guess"
    m.handshake.sensor_id = 7
    data = m.SerializeToString()
    start = time.monotonic()
    s.sendall(struct.pack("<I", len(data)) + data)
    reply = b""
    while True:
        got = s.recv(4096)
        if not got:
            break
        reply += got
    results.append((time.monotonic() - start, reply))
results = []
threads = [threading.Thread(target=wrong, args=(results,)) for _ in range(20)]
for t in threads: t.start()
for t in threads: t.join()
assert len(results) == 20
for waited, reply in results:
    assert b"wrong token" in reply, reply
    assert waited > 0.9, waited
# A token that is not UTF-8: refused as malformed, and protobuf's own
# complaint kept out of the server's log.
s = socket.create_connection(("127.0.0.1", port), timeout=10)
m = pb.Envelope()
m.handshake.protocol_version = 1
m.handshake.token = "AAAA"
data = m.SerializeToString().replace(b"AAAA", b"\xff\xfe\xfd\xfc")
s.sendall(struct.pack("<I", len(data)) + data)
reply = s.recv(4096)
assert b"not a valid trimo.wire.Envelope" in reply, reply
print("hostile peers: server peak %.0f MiB, wrong tokens answered after %.2f-%.2f s"
      % (peak, min(r[0] for r in results), max(r[0] for r in results)))
PY
kill -INT "$server_pid"
wait "$server_pid" || true
server_pid=""
if grep -q "libprotobuf" "$dir/server.err"; then
  echo "protobuf wrote to the server's log: $(grep libprotobuf "$dir/server.err" | head -3)" >&2; exit 1
fi
wrong_lines=$(grep -c "wrong token" "$dir/server.err" || true)
[ "$wrong_lines" -le 2 ] ||
  { echo "20 wrong tokens took $wrong_lines log lines: $(cat "$dir/server.err")" >&2; exit 1; }
/usr/bin/python3 - "$dir/server.json" <<'PY'
import json, sys
server = json.load(open(sys.argv[1]))
assert server["peers"]["wrong_tokens"] == 20, server["peers"]
assert server["peers"]["connections"] >= 220, server["peers"]
assert server["clients"] == [], server["clients"]
PY

# -- 4. A server that takes connections and never answers.
/usr/bin/python3 - "$dir" <<'PY' &
import socket, sys, time
s = socket.socket()
s.bind(("127.0.0.1", 0))
s.listen(8)  # never accepted: the kernel completes the connections
open(sys.argv[1] + "/mute.port", "w").write(str(s.getsockname()[1]))
time.sleep(40)
PY
pids+=($!)
for _ in $(seq 1 100); do
  [ -s "$dir/mute.port" ] && break
  sleep 0.05
done
start=$(date +%s)
set +e
TRIMO_TOKEN="$token" timeout 30 "$trimo" client --server "127.0.0.1:$(cat "$dir/mute.port")" \
  --rig thesis4 --sensor 0 --seconds 20 --connect-timeout 3 > /dev/null 2> "$dir/mute.err"
rc=$?
set -e
took=$(( $(date +%s) - start ))
[ "$rc" -eq 1 ] || { echo "a client of a mute server exited $rc: $(cat "$dir/mute.err")" >&2; exit 1; }
[ "$took" -le 12 ] || { echo "a client of a mute server took $took s to give up" >&2; exit 1; }
grep -q "no handshake with 127.0.0.1:.* within 3 s" "$dir/mute.err" ||
  { echo "unclear error: $(cat "$dir/mute.err")" >&2; exit 1; }
echo "hostile peers test passed"
