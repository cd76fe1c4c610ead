#!/usr/bin/env python3
"""Per-scene table of one study of a `mfcalib validate` run (its report pools the scenes).

Usage: scripts/per-scene-table.py OUT/trials.csv [STUDY=time]
Columns are the study's steps (integration time for `time`). A cell is the mean rotation (deg) /
translation (cm) error of the converged runs and (converged/trials); runs the calibrator accepted
over the sweep's bound are counted in brackets. docs/validation.md quotes its output.
"""
import collections
import csv
import sys

rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["study"] == (sys.argv[2] if len(sys.argv) > 2 else "time")]
cells = collections.defaultdict(list)
for r in rows:
    cells[(r["scene"], float(r["integration_s"]))].append(r)
scenes = sorted({k[0] for k in cells})
steps = sorted({k[1] for k in cells})
print("| scene | " + " | ".join(f"{t:g} s" for t in steps) + " |")
print("|---|" + "---|" * len(steps))
for scene in scenes:
    out = []
    for t in steps:
        runs = cells[(scene, t)]
        ok = [r for r in runs if r["converged"] == "1"]
        bad = [r for r in runs if r["converged"] != "1" and r["calibrator_converged"] == "1"]
        if ok:
            rot = sum(float(r["rotation_deg"]) for r in ok) / len(ok)
            tra = sum(float(r["translation_cm"]) for r in ok) / len(ok)
            cell = f"{rot:.3f}/{tra:.2f} ({len(ok)}/{len(runs)})"
        else:
            cell = f"0/{len(runs)}"
        if bad:
            cell += f" [{len(bad)} accepted over the bound]"
        out.append(cell)
    print(f"| {scene} | " + " | ".join(out) + " |")
