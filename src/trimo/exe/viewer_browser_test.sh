#!/usr/bin/env bash
# The live viewer in headless Chromium: a server with the viewer and four
# simulated clients; web/test/viewer_test.mjs checks the page (connected,
# four sensors, a skeleton drawn where the server put it) and saves a
# screenshot in the build's test-artifacts folder.
set -euo pipefail
trimo="$1"
source_dir="$2"
artifacts="$3"
if [ ! -x /usr/bin/chromium ] || [ ! -d "$source_dir/web/node_modules/playwright-core" ]; then
  echo "chromium or playwright-core missing: run scripts/install-deps.sh" >&2
  exit 1
fi
# shellcheck source=test_server.sh
source "$(dirname "$0")/test_server.sh"
# The viewer wants a token: the page passes its own to the WebSocket.
start_server "$dir" --token view --seconds 40 --viewer-port 0 --viewer-token vt
for _ in $(seq 1 100); do
  grep -q "viewer on" "$dir/server.err" && break
  sleep 0.05
done
url=$(grep -o 'viewer on http://[0-9.:]*/?token=vt' "$dir/server.err" | cut -d' ' -f3)
[ -n "$url" ] || { echo "no viewer: $(cat "$dir/server.err")" >&2; exit 1; }
for i in 0 1 2 3; do
  "$trimo" client --server "127.0.0.1:$port" --token view --sensor "$i" \
    --seconds 35 > /dev/null 2>&1 &
  pids+=($!)
done
mkdir -p "$artifacts"
(cd "$source_dir/web" && timeout 90 node test/viewer_test.mjs "$url" 4 "$artifacts/viewer.png")
