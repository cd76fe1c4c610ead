#!/usr/bin/env python3
"""What a simulated capture's cloud holds in a box of the LiDAR frame (docs/validation.md, "What the
beam and the camera cost"): its points by ground-truth label and by object, and a cross-section.

Usage: scripts/cloud-section.py CAPTURE X0 X1 Y0 Y1 Z0 Z1 [--slope S]
  CAPTURE  a folder written by `mfcalib simulate` (its cloud.pcd, binary, with the simulator's
           ground-truth fields label and object; the scene's .glb beside it names the objects when
           the capture is a population member's in a --cache)
  X0..Z1   the box, metres, LiDAR frame (x forward, y left, z up)
  --slope  the cross-section's z is taken relative to S x (x - the box's middle x): for a surface
           that rises along x (a tilted sensor), so that its points stay in one row
Prints the counts, then the section across y (columns, 5 cm each) and z (rows, 5 cm each), each
cell the initial of the object most of its points belong to ('.' empty).
"""
import glob
import json
import os
import struct
import sys
from collections import Counter, defaultdict

LABELS = {0: "true", 1: "inflation", 2: "bleeding", 3: "erosion"}


def fail(msg):
    sys.exit(f"cloud-section.py: {msg}")


def read_header(data, path):
    end = data.find(b"DATA binary\n")
    if end < 0:
        fail(f"{path}: not a binary PCD")
    head = dict(line.split(" ", 1) for line in data[:end].decode().splitlines() if line and not line.startswith("#"))
    fields, sizes, types = head["FIELDS"].split(), head["SIZE"].split(), head["TYPE"].split()
    codes = {("F", "4"): "f", ("F", "8"): "d", ("U", "1"): "B", ("U", "2"): "H", ("U", "4"): "I",
             ("I", "1"): "b", ("I", "2"): "h", ("I", "4"): "i"}
    fmt = "<" + "".join(codes[(t, s)] for t, s in zip(types, sizes))
    for need in ("x", "y", "z", "label", "object"):
        if need not in fields:
            fail(f"{path}: no field '{need}' (a simulated capture's cloud has it)")
    return fields, fmt, end + len(b"DATA binary\n")


def object_names(capture):
    """1-based mesh-instance ids -> node names, from the member's .glb beside the capture folder."""
    glbs = glob.glob(capture.rstrip("/") + ".glb")
    if not glbs:
        return {}
    b = open(glbs[0], "rb").read()
    n = struct.unpack("<I", b[12:16])[0]
    nodes = [node for node in json.loads(b[20:20 + n])["nodes"] if "mesh" in node]
    return {k + 1: node.get("name", str(k + 1)) for k, node in enumerate(nodes)}


def main():
    args = sys.argv[1:]
    slope = 0.0
    if "--slope" in args:
        i = args.index("--slope")
        slope = float(args[i + 1])
        del args[i:i + 2]
    if len(args) != 7:
        sys.exit(__doc__)
    capture = args[0]
    x0, x1, y0, y1, z0, z1 = map(float, args[1:])
    path = os.path.join(capture, "cloud.pcd")
    if not os.path.isfile(path):
        fail(f"{path}: no such file")
    data = open(path, "rb").read()
    fields, fmt, start = read_header(data, path)
    size = struct.calcsize(fmt)
    ix, iy, iz, il, io = (fields.index(f) for f in ("x", "y", "z", "label", "object"))
    labels, objects = Counter(), Counter()
    cells = defaultdict(Counter)
    xm = 0.5 * (x0 + x1)
    for rec in struct.iter_unpack(fmt, data[start:start + size * ((len(data) - start) // size)]):
        x, y, z = rec[ix], rec[iy], rec[iz]
        if not (x0 < x < x1 and y0 < y < y1 and z0 < z < z1):
            continue
        labels[LABELS.get(rec[il], str(rec[il]))] += 1
        objects[rec[io]] += 1
        cells[(int((y - y0) / 0.05), int((z - slope * (x - xm) - z0) / 0.05))][rec[io]] += 1
    names = object_names(capture)
    print(f"{sum(labels.values())} points in the box; by label: " + ", ".join(f"{k} {v}" for k, v in labels.most_common()))
    print("by object: " + ", ".join(f"{names.get(k, k)} {v}" for k, v in objects.most_common(8)))
    initial = {k: (names.get(k, "?")[:1] or "?") for k in objects}
    print(f"\nsection: y from {y0} (left column) to {y1} m, z from {z0} (bottom row), 5 cm a cell")
    for gz in range(int((z1 - z0) / 0.05), -1, -1):
        row = "".join(initial[cells[(gy, gz)].most_common(1)[0][0]] if cells.get((gy, gz)) else "."
                      for gy in range(int((y1 - y0) / 0.05)))
        print(f"{z0 + 0.05 * gz:6.2f} {row}")


if __name__ == "__main__":
    main()
