# Sourced by the end-to-end tests: start_server DIR ARGS... starts
# `$trimo server --port 0 --bind 127.0.0.1 ARGS...` in the background,
# waits until it listens, and sets server_pid and port. The caller's
# trap must kill $server_pid.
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
