#!/usr/bin/env python3
"""How evenly a simulated capture's pulses fill a patch of the field of view.

Counts the capture's points (one per pulse when every pulse returns, as indoors) in cells of
CELL_DEG over a square of +-HALF_DEG around the direction of the point X Y Z, and prints the
elevation and azimuth profiles (row and column sums) with their swing about the mean and their
scatter against Poisson's. A rosette after 30 s is not even at this scale: docs/validation.md,
beam study, where this explains why the study weights inflation points by the pattern's density.

Usage: pulse-profile.py CAPTURE_DIR X Y Z [HALF_DEG=1] [CELL_DEG=0.04]   (LiDAR frame, metres)
Example: scripts/pulse-profile.py out/validate/captures/office-avia-30s-bf156105 4.165 -1.125 -0.582
"""
import math
import sys

import simcloud


def main(argv):
    if len(argv) < 5:
        sys.exit(__doc__)
    cap = argv[1]
    x, y, z = (float(v) for v in argv[2:5])
    half = float(argv[5]) if len(argv) > 5 else 1.0
    cell = float(argv[6]) if len(argv) > 6 else 0.04
    r = math.sqrt(x * x + y * y + z * z)
    if r < 1e-6 or not (half > 0 and 0 < cell < half):
        sys.exit("pulse-profile: the point must not be the origin, and 0 < CELL_DEG < HALF_DEG")
    az0, el0 = math.degrees(math.atan2(y, x)), math.degrees(math.asin(z / r))
    n = int(round(2 * half / cell))
    rows, cols = [0] * n, [0] * n
    for _, x0, y0, z0, _, ri in simcloud.points(cap, "pulse-profile"):
        if ri != 0:
            continue  # one point per pulse
        q = math.sqrt(x0 * x0 + y0 * y0 + z0 * z0)
        if q < 1e-6:
            continue
        da = math.degrees(math.atan2(y0, x0)) - az0
        de = math.degrees(math.asin(z0 / q)) - el0
        if abs(da) < half and abs(de) < half:
            rows[min(n - 1, int((de + half) / cell))] += 1
            cols[min(n - 1, int((da + half) / cell))] += 1
    for name, prof in (("elevation", rows), ("azimuth", cols)):
        m = sum(prof) / n
        if m == 0:
            sys.exit("pulse-profile: no pulses in that patch")
        sd = math.sqrt(sum((v - m) ** 2 for v in prof) / n)
        print(f"{name} profile, {cell} deg cells from {-half} deg: {prof}")
        print(f"  mean {m:.1f}, min {min(prof) / m - 1:+.0%}, max {max(prof) / m - 1:+.0%}, "
              f"sd {sd / math.sqrt(m):.2f} x Poisson's")


if __name__ == "__main__":
    main(sys.argv)
