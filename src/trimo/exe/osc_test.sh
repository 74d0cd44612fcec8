#!/usr/bin/env bash
# Fused skeletons out over OSC: a server with --osc and two simulated
# clients; a UDP receiver decodes the bundles (the OSC 1.0 encoding, by
# hand) and checks the addresses, a plausible pelvis and, once the server
# has scaled the walker's body (2 s), their knee angle.
set -euo pipefail
trimo="$1"
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
osc_port=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 - "$osc_port" > "$dir/osc.out" <<'PY' &
import socket, struct, sys, time
sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
sock.bind(("127.0.0.1", int(sys.argv[1])))
sock.settimeout(1.0)

def string(b, i):
    end = b.index(b"\0", i)
    s = b[i:end].decode()
    return s, (end + 4) & ~3

def message(b):
    path, i = string(b, 0)
    tags, i = string(b, i)
    args = []
    for t in tags[1:]:
        if t == "f":
            args.append(struct.unpack(">f", b[i:i + 4])[0]); i += 4
        elif t == "i":
            args.append(struct.unpack(">i", b[i:i + 4])[0]); i += 4
        else:
            raise ValueError("unexpected type " + t)
    return path, args

frames, pelvis, knees = 0, [], []
start = time.time()
while time.time() - start < 12 and (frames < 40 or len(knees) < 10):
    try:
        data = sock.recv(65536)
    except socket.timeout:
        continue
    assert data.startswith(b"#bundle\0"), data[:16]
    i = 16
    while i < len(data):
        (size,) = struct.unpack(">i", data[i:i + 4])
        path, args = message(data[i + 4:i + 4 + size])
        i += 4 + size
        if path == "/trimo/frame":
            frames += 1
            assert len(args) == 3
        elif path.startswith("/trimo/person/") and path.endswith("/SpineBase"):
            assert len(args) == 5, args
            pelvis.append(args[1])
        elif path.startswith("/trimo/person/") and path.endswith("/angle/knee_angle_r"):
            assert len(args) == 1, args
            knees.append(args[0])
assert frames >= 20, frames
assert len(knees) >= 10, "no knee angles"
# A walker's knee: between straight (a few degrees of hyperextension at
# most) and 90 degrees.
assert all(-15 < k < 100 for k in knees), (min(knees), max(knees))
assert pelvis, "no SpineBase"
# The simulated walker's pelvis stands about a metre above the floor.
mean = sum(pelvis) / len(pelvis)
assert 0.8 < mean < 1.2, mean
print("osc: %d bundles, pelvis height %.2f m, knee %.0f-%.0f deg" % (
    frames, mean, min(knees), max(knees)))
PY
receiver=$!
start_server "$dir" --token osc --seconds 8 --osc "127.0.0.1:$osc_port"
for i in 0 1; do
  "$trimo" client --server "127.0.0.1:$port" --token osc --sensor "$i" \
    --seconds 5 > /dev/null 2>&1 &
done
wait "$receiver" || { echo "receiver failed: $(cat "$dir/osc.out")" >&2; exit 1; }
cat "$dir/osc.out"
