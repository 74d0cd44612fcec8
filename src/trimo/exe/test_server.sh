# Sourced by the end-to-end tests. Makes the test's scratch folder $dir
# and, on exit, kills $server_pid and every pid in $pids and removes $dir.
# python_protocol SOURCE_DIR generates the wire messages for Python
# (trimo_pb2.py, for Debian's /usr/bin/python3 and its python3-protobuf)
# into $dir.
# start_server DIR ARGS... starts `$trimo server --port 0 --bind 127.0.0.1
# ARGS...` in the background, waits until it listens, and sets server_pid
# and port.
dir=$(mktemp -d)
server_pid=""
pids=()
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null || true
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$dir"
}
trap cleanup EXIT

start_server() {
  local dir="$1"; shift
  timeout 60 "$trimo" server --port 0 --bind 127.0.0.1 "$@" > "$dir/server.json" 2> "$dir/server.err" &
  server_pid=$!
  port=""
  for _ in $(seq 1 100); do
    port=$(grep -o 'listening on 127.0.0.1:[0-9]*' "$dir/server.err" | cut -d: -f2 || true)
    [ -n "$port" ] && return 0
    sleep 0.05
  done
  echo "server did not start: $(cat "$dir/server.err")" >&2
  return 1
}

python_protocol() {
  protoc --python_out="$dir" -I "$1/src/trimo/protocol" "$1/src/trimo/protocol/trimo.proto"
}
