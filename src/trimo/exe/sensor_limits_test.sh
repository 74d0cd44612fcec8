#!/usr/bin/env bash
# Sensors that misbehave, with the token, against a real server on
# loopback:
#  1. a half-open connection of sensor 2 (handshaken, then silent, never
#     closed): the real client of sensor 2 is told "already connected",
#     tries again, and replaces the stale connection within 2 s; it loses
#     none of its frames (it used to exit, three quarters of them lost);
#  2. a client sending 300 body frames a second against --max-frame-rate
#     60 has what is beyond the limit (after a 10 s burst's worth) dropped
#     and counted, not recorded;
#  3. frames stamped before the previous one are recorded, counted and not
#     fused; a joint 1e308 m away ends the connection with an error that
#     says so.
set -euo pipefail
trimo="$1"
source_dir="$2"
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
python_protocol "$source_dir"
cat > "$dir/peer.py" <<'PY'
import socket, struct, sys, time
sys.path.insert(0, sys.argv[1])
import trimo_pb2 as pb

def connect(port, sensor, token="t"):
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    m = pb.Envelope()
    m.handshake.protocol_version = 1
    m.handshake.token = token
    m.handshake.sensor_id = sensor
    m.handshake.client_name = "test peer"
    send(s, m)
    return s

def send(s, m):
    data = m.SerializeToString()
    s.sendall(struct.pack("<I", len(data)) + data)

def body_frame(sensor, sequence, t_ns, z=2.5):
    m = pb.Envelope()
    f = m.body_frame
    f.sensor_id = sensor
    f.sequence = sequence
    f.t_client_ns = t_ns
    b = f.bodies.add()
    b.tracking_id = 1
    for j in range(25):
        joint = b.joints.add()
        joint.position.x = 0.02 * j
        joint.position.y = 0.8 - 0.05 * j
        joint.position.z = z
        joint.state = pb.TRACKED
    return m

def answer_syncs(s, seconds):
    """Answers the server's clock exchanges for `seconds` (this peer's
    clock is CLOCK_MONOTONIC), so that its frames are judged as a synced
    client's."""
    s.settimeout(0.05)
    buf = b""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            chunk = s.recv(65536)
        except socket.timeout:
            continue
        if not chunk:
            break
        buf += chunk
        while len(buf) >= 4:
            (n,) = struct.unpack("<I", buf[:4])
            if len(buf) < 4 + n:
                break
            m = pb.Envelope()
            m.ParseFromString(buf[4:4 + n])
            buf = buf[4 + n:]
            if m.HasField("time_sync_request"):
                r = pb.Envelope()
                r.time_sync_reply.sequence = m.time_sync_request.sequence
                r.time_sync_reply.t1_server_ns = m.time_sync_request.t1_server_ns
                t = time.monotonic_ns()
                r.time_sync_reply.t2_client_ns = t
                r.time_sync_reply.t3_client_ns = t
                send(s, r)
    s.settimeout(10)

def read_all(s, seconds):
    """Everything the server sends for `seconds` or until it closes."""
    s.settimeout(seconds)
    got = b""
    try:
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            got += chunk
    except (socket.timeout, ConnectionResetError):
        pass
    return got
PY

start_server "$dir" --token t --record "$dir/s.trec" --seconds 16 --json \
  --max-frame-rate 60

# -- 1. A half-open connection of sensor 2, then its real client.
/usr/bin/python3 - "$dir" "$port" <<'PY' > "$dir/stale.out" &
import sys
exec(open(sys.argv[1] + "/peer.py").read())
s = connect(int(sys.argv[2]), 2)
# Silent from here on, as a client whose cable was pulled.
print(read_all(s, 8).decode("latin-1"))
PY
pids+=($!)
sleep 0.3
timeout 30 "$trimo" client --server "127.0.0.1:$port" --token t --rig thesis4 --sensor 1 \
  --seconds 4 --json > "$dir/client.json" 2> "$dir/client.err" &
client_pid=$!

# -- 2. 300 frames a second for 4 s from sensor 5.
/usr/bin/python3 - "$dir" "$port" <<'PY'
import sys, time
exec(open(sys.argv[1] + "/peer.py").read())
s = connect(int(sys.argv[2]), 5)
start = time.monotonic()
t0 = time.monotonic_ns()
i = 0
while time.monotonic() - start < 4:
    send(s, body_frame(5, i, t0 + i * 3_333_333))
    i += 1
    time.sleep(max(0, start + i / 300 - time.monotonic()))
open(sys.argv[1] + "/flood.count", "w").write(str(i))
# -- 3. Time going backwards, then a joint 1e308 m away.
s3 = connect(int(sys.argv[2]), 6)
answer_syncs(s3, 1.5)
now = time.monotonic_ns()
ms = 1_000_000
for k, t in enumerate([now - 100 * ms, now - 67 * ms, now - 90 * ms, now - 34 * ms]):
    send(s3, body_frame(6, k, t))
send(s3, body_frame(6, 9, now + 99_000_000, z=1e308))
reply = read_all(s3, 5)
assert b"m from the sensor" in reply, reply
# Closed once the server has read every frame (an abrupt close would
# reset the connection and lose what is in flight).
s.shutdown(socket.SHUT_WR)
read_all(s, 5)
PY

wait "$client_pid" || { echo "the real client of sensor 2 failed: $(cat "$dir/client.err")" >&2; exit 1; }
wait "$server_pid"
server_pid=""
grep -q "replaced by a new connection of sensor 2" "$dir/stale.out" ||
  { echo "the stale connection was not told: $(cat "$dir/stale.out")" >&2; exit 1; }
grep -q "sensor 2: a new connection from .* replaces the one from" "$dir/server.err" ||
  { echo "no replacement logged: $(cat "$dir/server.err")" >&2; exit 1; }
"$trimo" info --json "$dir/s.trec" > "$dir/info.json"
/usr/bin/python3 - "$dir" <<'PY'
import json, sys
d = sys.argv[1]
server = json.load(open(d + "/server.json"))
client = json.load(open(d + "/client.json"))
info = json.load(open(d + "/info.json"))
frames = {s["id"]: s["frames"] for s in info["sensors"]}
by_sensor = {}
for c in server["clients"]:
    by_sensor.setdefault(c["sensor_id"], []).append(c)
# 1. The real client: back within 2 s, every frame it sent recorded.
assert server["peers"]["replaced"] == 1, server["peers"]
assert client["connections"] >= 2, client
assert frames[2] == client["frames_sent"] >= 110, (frames, client)
# 2. The flood: 10 s at 60 Hz as a burst, then 60 a second for the 4 s
# it lasted (6 s if the server read it late).
sent = int(open(d + "/flood.count").read())
flood = by_sensor[5][0]
assert sent > 1000, sent
assert 600 + 60 * 4 - 30 <= flood["body_frames"] <= 600 + 60 * 6, (flood, sent)
assert flood["rate_limited_frames"] == sent - flood["body_frames"], (flood, sent)
assert frames[5] == flood["body_frames"], (frames, flood)
# 3. One frame stamped before the one before it; the far joint refused.
far = by_sensor[6][0]
assert far["backwards_frames"] == 1, far
assert frames[6] == 4, frames
assert "1e+308 m from the sensor" in far["closed_because"], far
print("sensor limits: replaced after %d connections, flood %d of %d recorded"
      % (client["connections"], flood["body_frames"], sent))
PY
echo "sensor limits test passed"
