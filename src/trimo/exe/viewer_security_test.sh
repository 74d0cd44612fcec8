#!/usr/bin/env bash
# The viewer as a web page of another site, or another user, would reach
# it: it listens on loopback unless told otherwise; with --viewer-token
# the page, /state.json and /ws want the token (the page's scripts do
# not); a WebSocket opened from another origin and a request for another
# host name (DNS rebinding) are refused; a long idle request or an
# oversized one is cut off.
set -euo pipefail
trimo="$1"
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
start_server "$dir" --token t --seconds 20 --viewer-port 0 --viewer-token vt-123
for _ in $(seq 1 100); do
  grep -q "viewer on" "$dir/server.err" && break
  sleep 0.05
done
grep -q "viewer on http://127.0.0.1:[0-9]*/?token=vt-123" "$dir/server.err" ||
  { echo "viewer address: $(cat "$dir/server.err")" >&2; exit 1; }
viewer_port=$(grep -o 'viewer on http://127.0.0.1:[0-9]*' "$dir/server.err" | cut -d: -f3)
# Listening on loopback only.
if ss -ltnH "sport = :$viewer_port" | grep -qv "127.0.0.1:$viewer_port"; then
  echo "the viewer listens beyond loopback: $(ss -ltn "sport = :$viewer_port")" >&2; exit 1
fi
python3 - "$viewer_port" <<'PY'
import socket, sys
port = int(sys.argv[1])

def request(path, extra=b"", host=None):
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    host = host or ("127.0.0.1:%d" % port)
    s.sendall(b"GET " + path.encode() + b" HTTP/1.1\r\nHost: " + host.encode() + b"\r\n" + extra + b"\r\n")
    reply = b""
    while True:
        got = s.recv(65536)
        if not got:
            break
        reply += got
        if b"\r\n\r\n" in reply and reply.startswith(b"HTTP/1.1 101"):
            break
    return reply

def status(reply):
    return int(reply.split(b" ", 2)[1])

upgrade = (b"Upgrade: websocket\r\nConnection: Upgrade\r\n"
           b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n")
checks = [
    ("/", b"", None, 403),
    ("/?token=wrong", b"", None, 403),
    ("/?token=vt-123", b"", None, 200),
    ("/state.json", b"", None, 403),
    ("/state.json?token=vt-123", b"", None, 200),
    ("/viewer.js", b"", None, 200),
    ("/ws", upgrade, None, 403),
    ("/ws?token=vt-123", upgrade, None, 101),
    ("/ws?token=vt-123", upgrade + b"Origin: http://127.0.0.1:%d\r\n" % port, None, 101),
    ("/ws?token=vt-123", upgrade + b"Origin: http://evil.example\r\n", None, 403),
    ("/state.json?token=vt-123", b"", "evil.example:%d" % port, 403),
    ("/state.json?token=vt-123", b"", "localhost:%d" % port, 200),
]
for path, extra, host, want in checks:
    got = request(path, extra, host)
    assert status(got) == want, (path, extra, host, got[:300])
assert b"wants its token" in request("/state.json")
assert b"may not read this viewer" in request("/ws?token=vt-123", upgrade + b"Origin: http://evil.example\r\n")
# A request larger than the viewer takes is cut off.
s = socket.create_connection(("127.0.0.1", port), timeout=10)
try:
    s.sendall(b"GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * 200000 + b"\r\n\r\n")
    reply = s.recv(4096)
except (ConnectionResetError, BrokenPipeError):
    reply = b""
assert not reply.startswith(b"HTTP/1.1 200"), reply[:200]
print("viewer security: %d requests answered as expected" % len(checks))
PY
echo "viewer security test passed"
