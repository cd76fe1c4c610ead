#!/usr/bin/env python3
"""The inflation of one straight depth edge, counted from a simulated capture's pulses.

Every pulse whose ray crosses the plane through the edge A-B and its outward direction O, between
A and B (5 mm in from each end), is binned by its offset beyond the edge along O; per bin, the share
of pulses that report the foreground object is P(foreground | offset), and its integral over
offsets >= 0 is E[e], the quantity the calibrator's beam model predicts (docs/validation.md, beam
study). Also prints twice the mean offset of the inflation points (label 1) in the strip, the beam
study's estimator, for comparison. Pulses that return nothing are not in the cloud, so beyond an
edge with nothing behind it the shares read too high.

Usage: edge-strip-count.py CAPTURE_DIR OBJECT_ID AX AY AZ BX BY BZ OX OY OZ [BIN_MM=0.5] [FROM_MM=-4] [TO_MM=12]
(points in the LiDAR frame, metres; OBJECT_ID as in the beam study's beam_samples_*.csv).
Example (office's desk top, docs/validation.md):
  scripts/edge-strip-count.py out/validate/captures/office-avia-30s-bf156105 25 \\
      4.187 -1.155 -0.5803 4.147 -1.097 -0.5803 0 0 -1
"""
import math
import sys

import simcloud


def main(argv):
    if len(argv) < 12:
        sys.exit(__doc__)
    cap, obj_id = argv[1], int(argv[2])
    A = [float(v) for v in argv[3:6]]
    B = [float(v) for v in argv[6:9]]
    O = [float(v) for v in argv[9:12]]
    bin_m = (float(argv[12]) if len(argv) > 12 else 0.5) / 1000
    lo_m = (float(argv[13]) if len(argv) > 13 else -4.0) / 1000
    hi_m = (float(argv[14]) if len(argv) > 14 else 12.0) / 1000
    sub = lambda a, b: [a[i] - b[i] for i in range(3)]
    dot = lambda a, b: sum(a[i] * b[i] for i in range(3))
    cross = lambda a, b: [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    AB = sub(B, A)
    L = math.sqrt(dot(AB, AB))
    u = [c / L for c in AB]
    O = sub(O, [dot(O, u) * c for c in u])  # outward, perpendicular to the edge
    On = math.sqrt(dot(O, O))
    if L < 1e-6 or On < 1e-6:
        sys.exit("edge-strip-count: A and B must differ and O must not lie along the edge")
    O = [c / On for c in O]
    n = cross(u, O)  # normal of the plane through the edge and O
    tot, fg, infl = {}, {}, {}
    for lab, x0, y0, z0, obj, ri in simcloud.points(cap, "edge-strip-count"):
        r = math.sqrt(x0 * x0 + y0 * y0 + z0 * z0)
        if r < 1e-6:
            continue
        d = [x0 / r, y0 / r, z0 / r]
        den = dot(n, d)
        if abs(den) < 1e-9:
            continue
        s = dot(n, A) / den
        if s <= 0:
            continue
        q = sub([s * c for c in d], A)
        along, off = dot(q, u), dot(q, O)
        if along < 0.005 or along > L - 0.005 or off < lo_m or off >= hi_m:
            continue
        k = math.floor(off / bin_m)
        if ri == 0:
            tot[k] = tot.get(k, 0) + 1
        if obj == obj_id:
            fg[k] = fg.get(k, 0) + 1
            if lab == 1:
                infl.setdefault(k, []).append(off)
    if not tot:
        sys.exit("edge-strip-count: no pulse crosses that strip")
    e = 0.0
    print("offset [mm]  pulses  foreground  inflation  P(fg)")
    for k in sorted(tot):
        p = min(1.0, fg.get(k, 0) / tot[k])
        if k >= 0:
            e += p * bin_m
        print(f"{(k + 0.5) * bin_m * 1000:10.2f}  {tot[k]:6d}  {fg.get(k, 0):10d}  {len(infl.get(k, [])):9d}  {p:5.2f}")
    offs = [o for v in infl.values() for o in v if o >= 0]
    print(f"E[e] from the pulse counts: {e * 1000:.2f} mm")
    if offs:
        print(f"twice the mean offset of the {len(offs)} inflation points: {2000 * sum(offs) / len(offs):.2f} mm")


if __name__ == "__main__":
    main(sys.argv)
