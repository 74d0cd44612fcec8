#!/usr/bin/env bash
# End to end: `trimo export --format mot` read by an independent parser
# written from OpenSim's description of its Storage files (a name line,
# key=value header lines up to "endheader", a tab-separated label line,
# nRows rows of nColumns numbers, angles in degrees when inDegrees=yes):
# counts, the coordinate names of OpenSim's gait models, the values against
# the angles-csv export, and the knee angles against the angle between the
# exported TRC's thigh and shank (no model involved).
set -euo pipefail
trimo="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

"$trimo" simulate --motion "$2/data/mocap/cmu/35_01.amc" --rig thesis4 \
  --seconds 8 --out "$dir/walk.trec" --quiet > /dev/null
"$trimo" fuse "$dir/walk.trec" --method trimo --out "$dir/fused.trec" --quiet > /dev/null
for format in mot angles-csv trc; do
  "$trimo" export "$dir/fused.trec" --format "$format" --out "$dir/walk.$format" \
    --quiet > /dev/null
done
# A recording without fused frames: a clear error, exit 2, no file.
if "$trimo" export "$dir/walk.trec" --format mot --out "$dir/none.mot" \
  --quiet 2> "$dir/err"; then
  echo "export of unfused frames succeeded" >&2; exit 1
fi
grep -q "fused" "$dir/err" || { cat "$dir/err" >&2; exit 1; }
[ ! -e "$dir/none.mot" ] || { echo "a file was left behind" >&2; exit 1; }

python3 - "$dir" <<'PY'
import csv, math, sys
d = sys.argv[1]

def read_storage(path):
    with open(path) as f:
        lines = f.read().split("\n")
    name = lines[0]
    header = {}
    i = 1
    while lines[i].strip() != "endheader":
        if "=" in lines[i]:
            k, v = lines[i].split("=", 1)
            header[k.strip()] = v.strip()
        i += 1
    labels = lines[i + 1].split("\t")
    rows = [[float(x) for x in l.split("\t")] for l in lines[i + 2:] if l.strip()]
    return name, header, labels, rows

name, header, labels, rows = read_storage(d + "/walk.mot")
assert header.get("inDegrees") == "yes", header
assert header.get("version") == "1", header
assert int(header["nRows"]) == len(rows), (header["nRows"], len(rows))
assert int(header["nColumns"]) == len(labels), (header["nColumns"], len(labels))
assert all(len(r) == len(labels) for r in rows)
expected = ["time", "pelvis_tilt", "pelvis_list", "pelvis_rotation",
            "pelvis_tx", "pelvis_ty", "pelvis_tz"]
for side in "rl":
    expected += [f"hip_flexion_{side}", f"hip_adduction_{side}",
                 f"hip_rotation_{side}", f"knee_angle_{side}",
                 f"ankle_angle_{side}"]
expected += ["lumbar_extension", "lumbar_bending", "lumbar_rotation",
             "neck_flexion", "neck_bending"]
for side in "rl":
    expected += [f"arm_flex_{side}", f"arm_add_{side}", f"arm_rot_{side}",
                 f"elbow_flex_{side}"]
assert labels == expected, labels
assert len(rows) >= 200, len(rows)
times = [r[0] for r in rows]
assert all(b > a for a, b in zip(times, times[1:])), "time not increasing"

with open(d + "/walk.angles-csv") as f:
    table = list(csv.reader(f))
assert table[0] == expected, table[0]
assert len(table) - 1 == len(rows)
worst = max(abs(float(a) - b) for row, r in zip(table[1:], rows)
            for a, b in zip(row, r))
assert worst < 1e-5, worst

# The TRC: Frame#, Time, then X/Y/Z per marker (mm).
with open(d + "/walk.trc") as f:
    trc = f.read().split("\n")
markers = trc[3].split("\t")[2::3]
col = {m: 2 + 3 * i for i, m in enumerate(markers)}
points = {}
for line in trc[5:]:
    cells = line.split("\t")
    if len(cells) < 3 or not cells[1]:
        continue
    points[round(float(cells[1]), 4)] = cells

def point(cells, m):
    c = col[m]
    if not cells[c]:
        return None
    return [float(x) for x in cells[c:c + 3]]

def angle(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - b[i] for i in range(3)]
    dot = sum(x * y for x, y in zip(u, v))
    cross = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
             u[0] * v[1] - u[1] * v[0]]
    return math.degrees(math.atan2(math.sqrt(sum(x * x for x in cross)), dot))

knee = labels.index("knee_angle_r")
sq, n = 0.0, 0
for r in rows:
    cells = points.get(round(r[0], 4))
    if cells is None:
        continue
    p = [point(cells, m) for m in ("HipRight", "KneeRight", "AnkleRight")]
    if None in p:
        continue
    sq += (r[knee] - angle(*p)) ** 2
    n += 1
assert n >= 200, n
rmse = math.sqrt(sq / n)
# The model's rigid thigh and shank against the fused joints' own lengths,
# which vary by their error (a few cm): a few degrees apart.
assert rmse < 6, rmse
print(f"mot: {len(rows)} rows x {len(labels)} columns; knee against the TRC's "
      f"segments {rmse:.2f} deg RMS")
PY

# A damaged recording (a checksum failure at 90 %, among its fused
# frames, which follow the ground truth): used up to the
# damage with a warning that says where; refused with --strict.
python3 - "$dir/fused.trec" "$dir/damaged.trec" <<'PY'
import sys
data = bytearray(open(sys.argv[1], "rb").read())
at = 9 * len(data) // 10
data[at] ^= 0xFF
data[at + 1] ^= 0xFF
open(sys.argv[2], "wb").write(data)
PY
"$trimo" export "$dir/damaged.trec" --format mot --out "$dir/part.mot" --quiet \
  > /dev/null 2> "$dir/warn"
grep -q "warning: .*damaged after its [0-9]* intact records" "$dir/warn" ||
  { cat "$dir/warn" >&2; exit 1; }
[ -s "$dir/part.mot" ] || { echo "nothing exported before the damage" >&2; exit 1; }
for cmd in "export $dir/damaged.trec --format mot --out $dir/strict.mot" \
           "report $dir/damaged.trec --out $dir/strict.html" \
           "calibrate $dir/damaged.trec --method wand --out $dir/strict.json"; do
  set +e
  # shellcheck disable=SC2086
  "$trimo" $cmd --strict --quiet > /dev/null 2> "$dir/err"
  code=$?
  set -e
  [ "$code" -eq 2 ] && grep -q "refused (--strict)" "$dir/err" ||
    { echo "trimo $cmd --strict: exit $code: $(cat "$dir/err")" >&2; exit 1; }
done
echo "damaged recording: warned, and refused with --strict"
