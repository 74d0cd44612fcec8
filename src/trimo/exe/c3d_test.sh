#!/usr/bin/env bash
# End to end: `trimo export --format c3d` checked by an independent reader
# written from the C3D description (tools/c3d_reference.py) against the
# TRC export of the same frames; a file that reader writes in the integer
# format read by `trimo info`; a DEC-order file refused by name; the export
# played back as a motion by `trimo simulate`.
set -euo pipefail
trimo="$1"
reference="$2/tools/c3d_reference.py"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

"$trimo" simulate --motion walk_arm_swing --rig thesis4 --seconds 4 \
  --out "$dir/walk.trec" > /dev/null 2>&1
"$trimo" fuse "$dir/walk.trec" --method trimo --out "$dir/fused.trec" > /dev/null 2>&1
"$trimo" export "$dir/fused.trec" --format c3d --out "$dir/walk.c3d" > /dev/null 2>&1
"$trimo" export "$dir/fused.trec" --format trc --out "$dir/walk.trc" > /dev/null 2>&1
python3 "$reference" read "$dir/walk.c3d" > "$dir/c3d.json"
python3 - "$dir" <<'PY'
import json, os, sys
d = sys.argv[1]
c = json.load(open(os.path.join(d, "c3d.json")))
assert c["float"] and c["rate_hz"] == 30 and c["units"] == "mm", (c["rate_hz"], c["units"])
assert c["points"] == 25 and c["labels"][0] == "SpineBase" and c["labels"][24] == "ThumbRight", c["labels"]
# The TRC of the same frames: header lines, then Frame#, Time, X/Y/Z per marker.
rows = [l.rstrip("\n").split("\t") for l in open(os.path.join(d, "walk.trc"))]
names = rows[3][2::3][:25]
assert [n for n in names] == c["labels"], (names, c["labels"])
data = [r for r in rows[5:] if r and r[0].strip().isdigit()]
assert len(data) == len(c["frames"]), (len(data), len(c["frames"]))
checked = 0
for row, frame, res in zip(data, c["frames"], c["residuals"]):
    for k in range(25):
        cells = row[2 + 3 * k : 5 + 3 * k]
        if cells[0] == "":
            assert frame[k] is None, (row[0], k)
            continue
        trc = [float(v) for v in cells]
        assert all(abs(a - b) < 0.01 for a, b in zip(trc, frame[k])), (trc, frame[k])
        assert 1 <= res[k] <= 255, res[k]
        checked += 1
assert checked > 25 * len(data) // 2, checked
print(f"c3d: {len(data)} frames, {checked} points equal to the TRC's")
PY

python3 "$reference" write-int "$dir/int.c3d"
"$trimo" info "$dir/int.c3d" --json > "$dir/info.json"
python3 - "$dir/info.json" <<'PY'
import json, sys
i = json.load(open(sys.argv[1]))
assert i["kind"] == "c3d" and i["frames"] == 3 and i["rate_hz"] == 100, i
assert i["markers"] == 2 and i["units"] == "mm", i
PY
python3 "$reference" write-dec "$dir/dec.c3d"
if "$trimo" info "$dir/dec.c3d" > /dev/null 2> "$dir/err"; then
  echo "trimo info accepted a DEC-order C3D" >&2; exit 1
fi
grep -q "dec.c3d: DEC byte order is not supported" "$dir/err"

# The exported joint centres play back as the simulator's motion; a file
# of markers (the reference's heel markers) is refused by name.
"$trimo" simulate --motion "$dir/walk.c3d" --rig thesis3 --seconds 2 \
  --out "$dir/replay.trec" --json > "$dir/replay.json" 2> "$dir/replay.log"
python3 - "$dir/replay.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["records"] > 100, s
PY
if "$trimo" simulate --motion "$dir/int.c3d" --seconds 1 --out "$dir/m.trec" \
    > /dev/null 2> "$dir/err"; then
  echo "trimo simulate accepted a C3D of markers as a motion" >&2; exit 1
fi
grep -q "int.c3d: its 2 points (LHEE, RHEE) are not joint centres" "$dir/err"
echo "c3d test passed"
