#!/usr/bin/env python3
"""Two captures of the same scan, point by point: how many points differ, how far their noise-free
points move along the ray, how many change intensity, object or label, and the label counts.
For simulator changes that keep the pulses (the same scene, seed and pattern), e.g.
`mfcalib simulate scenes/lab.glb -o A --time 5 --no-image --edge-refinement full`, the same into B
with `--edge-refinement local`, then `scripts/compare-clouds.py A B` (docs/simulator.md).

usage: compare-clouds.py CAPTURE_A CAPTURE_B"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import simcloud  # noqa: E402

LABELS = ("true", "inflation", "bleeding", "erosion")


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: compare-clouds.py CAPTURE_A CAPTURE_B")
    a = list(simcloud.records(argv[1], "compare-clouds.py"))
    b = list(simcloud.records(argv[2], "compare-clouds.py"))
    if len(a) != len(b):
        sys.exit(f"compare-clouds.py: {len(a)} points against {len(b)}: not the same scan")
    moved, far, intensity, dint, obj, lab = [], 0, 0, 0.0, 0, 0
    for p, q in zip(a, b):
        if p == q:
            continue
        d = abs(math.hypot(p[5], p[6], p[7]) - math.hypot(q[5], q[6], q[7]))
        moved.append(d)
        far += d > 0.05
        if p[3] != q[3]:
            intensity += 1
            dint += abs(p[3] - q[3])
        obj += p[11] != q[11]
        lab += p[4] != q[4]
    moved.sort()

    def q_mm(f):
        return 1e3 * moved[min(len(moved) - 1, int(f * len(moved)))] if moved else 0.0

    n = max(1, len(a))
    print(f"{len(a)} points; {len(moved)} differ ({100.0 * len(moved) / n:.2f} %): range change median "
          f"{q_mm(0.5):.2f} mm, 90 % {q_mm(0.9):.2f} mm, 99 % {q_mm(0.99):.1f} mm, {far} beyond 5 cm; "
          f"{intensity} change intensity (by {dint / max(1, intensity):.2f} on average), {obj} name another "
          f"object, {lab} carry another label")
    for k, name in enumerate(LABELS):
        print(f"{name}: {sum(p[4] == k for p in a)} -> {sum(q[4] == k for q in b)}")


if __name__ == "__main__":
    main(sys.argv)
