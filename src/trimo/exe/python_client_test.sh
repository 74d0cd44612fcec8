#!/usr/bin/env bash
# The Python example client (examples/python_client.py, with Debian's
# python3-protobuf) connects, syncs and sends frames that the server
# records.
set -euo pipefail
trimo="$1"
source_dir="$2"
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
python_protocol "$source_dir"
start_server "$dir" --token py --record "$dir/py.trec" --seconds 5
# Debian's Python: it has python3-protobuf.
timeout 30 /usr/bin/python3 "$source_dir/examples/python_client.py" --pb "$dir" --port "$port" \
  --token py --sensor 9 --seconds 2 > "$dir/client.out"
wait "$server_pid"
server_pid=""
"$trimo" info --json "$dir/py.trec" > "$dir/info.json"
python3 - "$dir/info.json" <<'PY'
import json, sys
info = json.load(open(sys.argv[1]))
assert [s["id"] for s in info["sensors"]] == [9], info["sensors"]
assert info["sensors"][0]["frames"] >= 45, info["sensors"]
assert info["messages"]["time_sync_reply"] >= 10, info["messages"]
PY
echo "python client test passed: $(cat "$dir/client.out")"
