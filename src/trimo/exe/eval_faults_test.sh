#!/usr/bin/env bash
# `trimo eval faults`, short form (3 client kills): every injected fault's
# row passes, and each row says what it measured.
set -euo pipefail
trimo="$1"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
timeout 280 "$trimo" eval faults --sets 3 --json --quiet > "$out"
python3 - "$out" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
rows = t["rows"]
assert len(rows) == 14, [r["fault"] for r in rows]
for r in rows:
    assert r["pass"] == "yes", r
    assert r["peak_rss_mib"] is not None and 0 < r["peak_rss_mib"] < 256, r
    if r["fault"] in ("viewer read from elsewhere", "hostile files"):
        continue  # no client streams in these
    assert r["sent"] is not None and r["sent"] > 50, r
    assert r["lost"] is not None and r["lost"] <= 2, r
by = {r["fault"]: r for r in rows}
assert by["client killed and restarted"]["recovery_s"] <= 2
assert by["half-open connection"]["recovery_s"] <= 2
for jump in ("client clock jumps +1 h", "client clock jumps -1 h"):
    assert by[jump]["recovery_s"] is not None and by[jump]["recovery_s"] <= 2, by[jump]
print("eval faults: %d rows pass" % len(rows))
PY
