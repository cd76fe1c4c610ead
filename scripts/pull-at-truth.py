#!/usr/bin/env python3
"""The edges' pull at the true extrinsic of every Livox member of a population run, beside what the
calibrator made of the member's starts (docs/validation.md, "Where the Livox runs fall short").

Usage: scripts/pull-at-truth.py OUT CACHE [--min-contrast C] [--correction off]
  OUT    a `mfcalib validate --population ...` output folder (its trials.jsonl)
  CACHE  the folder its captures were simulated into (--cache)
Runs build/tools/bench_edge_bias on each Livox member's capture (about 10 s each) and prints:
  - per member: the pull of all matches (one Gauss-Newton step from the truth), deg / cm, and how
    many of its runs the calibrator accepted within 0.1 deg / 1 cm;
  - the split: members whose pull is within 0.1 deg / 1 cm, and their runs within target, against
    the others;
  - per LiDAR model: the median pull, the median of each edge type's pull alone (cm), and the
    median share of the image height the middle 90 % of the matches span (the v column);
  - with --min-contrast C: the same pull with the matches under C grey levels of image contrast
    left out (EDGE_BIAS_MIN_CONTRAST), and how many members it brings within 0.1 deg / 1 cm;
  - with --correction off: every pull of the matches without the beam correction
    (EDGE_BIAS_PULL=off), for captures whose edges are not inflated (a thin beam: --sub-rays 1).
"""
import glob
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOOL = os.path.join(ROOT, "build", "tools", "bench_edge_bias")
TYPES = ("depth_continuous", "depth_discontinuous", "intensity")


def pull_line(out, name):
    """(rotation deg, translation cm) norms of the pull line `name`, or None."""
    m = re.search(r"\n\s+" + name + r"\s+rotation ([-+\d.]+) ([-+\d.]+) ([-+\d.]+)\s+translation ([-+\d.]+) ([-+\d.]+) ([-+\d.]+)", out)
    if not m:
        return None
    v = [float(x) for x in m.groups()]
    return (sum(x * x for x in v[:3]) ** 0.5, sum(x * x for x in v[3:]) ** 0.5)


def run_tool(capture, env_extra):
    env = dict(os.environ, **env_extra)
    r = subprocess.run([TOOL, capture], capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"pull-at-truth.py: {capture}: {r.stderr.strip()}")
    return r.stdout


def band(csv_path, capture):
    """The share of the image height the middle 90 % of the matches' v span."""
    height = int(re.search(r"height:\s*(\d+)", open(os.path.join(capture, "camera.yaml")).read()).group(1))
    vs = sorted(float(line.split(",")[2]) for line in open(csv_path).readlines()[1:])
    if len(vs) < 20:
        return None
    return (vs[int(0.95 * (len(vs) - 1))] - vs[int(0.05 * (len(vs) - 1))]) / height


def within(p):
    return p is not None and p[0] <= 0.1 and p[1] <= 1.0


def main():
    args = sys.argv[1:]
    min_contrast = None
    if "--min-contrast" in args:
        i = args.index("--min-contrast")
        min_contrast = args[i + 1]
        del args[i:i + 2]
    base_env = {}
    if "--correction" in args:
        i = args.index("--correction")
        if i + 1 >= len(args) or args[i + 1] != "off":
            sys.exit("pull-at-truth.py: --correction takes 'off'")
        base_env["EDGE_BIAS_PULL"] = "off"
        del args[i:i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    out_dir, cache = args
    if not os.access(TOOL, os.X_OK):
        sys.exit(f"pull-at-truth.py: build first (scripts/build.sh): {TOOL} not found")
    members = {}  # seed -> (model, [within target per run])
    for line in open(os.path.join(out_dir, "trials.jsonl")):
        r = json.loads(line)
        if r["lidar_model"].startswith("spin") or r.get("study") != "population":
            continue
        ok = bool(r["calibrator_converged"]) and r["rotation_deg"] <= 0.1 and r["translation_cm"] <= 1.0
        members.setdefault(str(r["member_seed"]), (r["lidar_model"], []))[1].append(ok)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed, (model, runs) in sorted(members.items()):
            found = [d for d in glob.glob(os.path.join(cache, f"pop-*-{seed}-{model}-*")) if os.path.isdir(d)]
            if len(found) != 1:
                sys.exit(f"pull-at-truth.py: {cache}: {len(found)} capture folders for member {seed} ({model})")
            csv_path = os.path.join(tmp, "matches.csv")
            text = run_tool(found[0], dict(base_env, EDGE_BIAS_CSV=csv_path))
            floor = (pull_line(run_tool(found[0], dict(base_env, EDGE_BIAS_MIN_CONTRAST=min_contrast)), "all")
                     if min_contrast else None)
            rows.append({"seed": seed, "model": model, "runs": runs, "all": pull_line(text, "all"),
                         "types": {t: pull_line(text, t) for t in TYPES}, "band": band(csv_path, found[0]),
                         "floor": floor})
            p = rows[-1]["all"]
            print(f"{os.path.basename(found[0])}: pull {p[0]:.3f} deg / {p[1]:.2f} cm, "
                  f"{sum(runs)} of {len(runs)} runs within target" if p else f"{found[0]}: no pull")
    near = [r for r in rows if within(r["all"])]
    far = [r for r in rows if not within(r["all"])]
    pulls = [r["all"] for r in rows if r["all"]]
    print(f"\n{len(rows)} Livox members; pull median {statistics.median(p[0] for p in pulls):.3f} deg / "
          f"{statistics.median(p[1] for p in pulls):.2f} cm, 90 % under {sorted(p[1] for p in pulls)[int(0.9 * len(pulls))]:.2f} cm")
    for name, group in (("within 0.1 deg / 1 cm", near), ("beyond", far)):
        print(f"pull {name}: {len(group)} members, {sum(sum(r['runs']) for r in group)} of "
              f"{sum(len(r['runs']) for r in group)} runs within target")
    print("\n| model | members | pull median, cm | " + " | ".join(TYPES) + " | matches' span of the image height |")
    print("|---|---:|---:|" + "---:|" * len(TYPES) + "---:|")
    for model in sorted({r["model"] for r in rows}) + ["all"]:
        g = [r for r in rows if model in ("all", r["model"])]
        med = lambda xs: f"{statistics.median(xs):.2f}" if xs else "-"
        cells = [med([r["types"][t][1] for r in g if r["types"][t]]) for t in TYPES]
        print(f"| {model} | {len(g)} | {med([r['all'][1] for r in g if r['all']])} | " + " | ".join(cells) +
              f" | {med([r['band'] for r in g if r['band'] is not None])} |")
    if min_contrast:
        fl = [(r["all"][1], r["floor"][1]) for r in rows if r["all"] and r["floor"]]
        print(f"\nwith matches under {min_contrast} grey levels left out: pull median {statistics.median(b for _, b in fl):.2f} cm "
              f"(all: {statistics.median(a for a, _ in fl):.2f}); {sum(b < a - 0.3 for a, b in fl)} members smaller by "
              f"more than 0.3 cm, {sum(b > a + 0.3 for a, b in fl)} larger; within 0.1 deg / 1 cm: "
              f"{sum(within(r['floor']) for r in rows)} (all: {len(near)})")


if __name__ == "__main__":
    main()
