#!/usr/bin/env python3
"""An independent C3D reader and writer, for trimo's tests.

Written from the C3D format's published description (c3d.org, "The C3D
File Format User Guide") with nothing but the standard library, sharing no
code with trimo's src/trimo/formats/c3d.cc:

  c3d_reference.py read FILE          prints the file's points as JSON
  c3d_reference.py write-int FILE     writes a small integer-format file
  c3d_reference.py write-dec FILE     the same, marked DEC byte order

The header is block 1 (512 bytes, 16-bit words, Intel little-endian):
byte 1 the parameter section's block, byte 2 the key 0x50, word 2 the
number of points, word 3 the analog measurements per frame, words 4 and 5
the first and last frame, words 7-8 the scale (a float; negative: the
point data are floats), word 9 the data's first block, words 11-12 the
frame rate. The parameter section starts with 4 bytes (the key 0x50 in the
second, the number of blocks in the third, the processor type, 84 for
Intel, in the fourth) and holds groups (a negative id) and parameters
(their group's id), each a name length, an id, the name, a 16-bit offset
from that word to the next item, then for parameters a type (-1 char, 1
byte, 2 int16, 4 float), the dimensions and the data, then a description.
Point data: per frame, per point, x, y, z and a fourth word whose low byte
is the residual (times |scale|) and high byte the camera mask, negative
for an invalid point.
"""
import json
import struct
import sys

BLOCK = 512


def read(path):
    b = open(path, "rb").read()
    assert b[1] == 0x50, "not a C3D file"
    param_at = (b[0] - 1) * BLOCK
    assert b[param_at + 3] == 84, "not Intel"
    points, analog, first, last = struct.unpack_from("<HHHH", b, 2)
    (scale,) = struct.unpack_from("<f", b, 12)
    (data_start,) = struct.unpack_from("<H", b, 16)
    (rate,) = struct.unpack_from("<f", b, 20)
    groups, params = {}, {}
    at = param_at + 4
    while True:
        name_len, gid = struct.unpack_from("<bb", b, at)
        if name_len == 0 or gid == 0:
            break
        name = b[at + 2 : at + 2 + abs(name_len)].decode("ascii")
        offset_at = at + 2 + abs(name_len)
        (offset,) = struct.unpack_from("<h", b, offset_at)
        if gid < 0:
            groups[-gid] = name
        else:
            p = offset_at + 2
            dtype, ndims = struct.unpack_from("<bB", b, p)
            dims = list(b[p + 2 : p + 2 + ndims])
            p += 2 + ndims
            count = 1
            for d in dims:
                count *= d
            size = count * abs(dtype)
            params[(gid, name)] = (dtype, dims, b[p : p + size])
        if offset == 0:
            break
        at = offset_at + offset
    named = {groups[g] + ":" + n: v for (g, n), v in params.items()}
    labels = []
    if "POINT:LABELS" in named:
        _, dims, raw = named["POINT:LABELS"]
        width = dims[0]
        labels = [raw[i : i + width].decode("ascii").rstrip() for i in range(0, len(raw), width)]
    floats = scale < 0
    word = 4 if floats else 2
    p = (data_start - 1) * BLOCK
    frames, residuals = [], []
    for _ in range(first, last + 1):
        row, res = [], []
        for _ in range(points):
            if floats:
                x, y, z, w = struct.unpack_from("<ffff", b, p)
                w = int(round(w))
            else:
                x, y, z, w = struct.unpack_from("<hhhh", b, p)
                x, y, z = x * abs(scale), y * abs(scale), z * abs(scale)
            p += 4 * word
            if w < 0:
                row.append(None)
                res.append(None)
            else:
                row.append([x, y, z])
                res.append((w & 0xFF) * abs(scale))
        p += analog * word
        frames.append(row)
        residuals.append(res)
    units = named.get("POINT:UNITS", (0, [], b""))[2].decode("ascii").strip()
    return {"rate_hz": rate, "points": points, "labels": labels, "units": units,
            "frames": frames, "residuals": residuals, "float": floats}


def write_int(path, processor=84):
    """2 points (LHEE, RHEE), 3 frames at 100 Hz, scale 0.1 mm."""
    header = bytearray(BLOCK)
    header[0], header[1] = 2, 0x50
    struct.pack_into("<HHHHH", header, 2, 2, 0, 1, 3, 0)
    struct.pack_into("<f", header, 12, 0.1)
    struct.pack_into("<HH", header, 16, 3, 0)
    struct.pack_into("<f", header, 20, 100.0)
    items = bytearray()
    # Group POINT (id 1), then POINT:LABELS char [4, 2] and POINT:UNITS.
    items += struct.pack("<bb", 5, -1) + b"POINT" + struct.pack("<h", 3) + b"\x00"
    labels = struct.pack("<bb", 6, 1) + b"LABELS"
    body = struct.pack("<bBBB", -1, 2, 4, 2) + b"LHEERHEE" + b"\x00"
    items += labels + struct.pack("<h", 2 + len(body)) + body
    units = struct.pack("<bb", 5, 1) + b"UNITS"
    body = struct.pack("<bBB", -1, 1, 2) + b"mm" + b"\x00"
    items += units + struct.pack("<h", 0) + body
    section = bytearray(BLOCK)
    section[1], section[2], section[3] = 0x50, 1, processor
    section[4 : 4 + len(items)] = items
    data = bytearray(BLOCK)
    p = 0
    for f in range(3):
        for k in range(2):
            struct.pack_into("<hhhh", data, p, 100 * (k + 1) + f, 200, 300, 5)
            p += 8
    open(path, "wb").write(bytes(header + section + data))


if __name__ == "__main__":
    verb, path = sys.argv[1], sys.argv[2]
    if verb == "read":
        print(json.dumps(read(path)))
    elif verb == "write-int":
        write_int(path)
    elif verb == "write-dec":
        write_int(path, processor=85)
    else:
        sys.exit("usage: c3d_reference.py read|write-int|write-dec FILE")
