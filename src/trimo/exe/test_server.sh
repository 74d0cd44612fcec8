# Sourced by the end-to-end tests. Makes the test's scratch folder $dir
# and, on exit, kills $server_pid and every pid in $pids and removes $dir.
# python_protocol SOURCE_DIR generates the wire messages for Python
# (trimo_pb2.py, for Debian's /usr/bin/python3 and its python3-protobuf)
# into $dir.
# start_server DIR ARGS... starts `$trimo server --port 0 --bind 127.0.0.1
# ARGS...` in the background, waits until it listens, and sets server_pid
# and port.
# wait_listening LOG: waits (5 s at most) until LOG, the stderr of a
# `trimo server` or `trimo calibrate` started with --port 0 --bind
# 127.0.0.1, says where it listens, and sets port.
dir=$(mktemp -d)
server_pid=""
pids=()
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null || true
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$dir"
}
trap cleanup EXIT

wait_listening() {
  port=""
  for _ in $(seq 1 100); do
    port=$(grep -o 'listening on 127.0.0.1:[0-9]*' "$1" | cut -d: -f2 || true)
    [ -n "$port" ] && return 0
    sleep 0.05
  done
  echo "did not start listening: $(cat "$1")" >&2
  return 1
}

start_server() {
  local dir="$1"; shift
  timeout 60 "$trimo" server --port 0 --bind 127.0.0.1 "$@" > "$dir/server.json" 2> "$dir/server.err" &
  server_pid=$!
  wait_listening "$dir/server.err"
}

python_protocol() {
  protoc --python_out="$dir" -I "$1/src/trimo/protocol" "$1/src/trimo/protocol/trimo.proto"
}
