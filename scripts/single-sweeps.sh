#!/usr/bin/env bash
# Simulated single sweeps (0.1 s) of every spinning LiDAR model in generated scenes of every kind,
# calibrated from starts perturbed by exactly 3 deg / 10 cm with the default configuration: the
# verdict profile is chosen from each capture (docs/calibrator.md, "Verdict profile"). One line per
# run (verdict, profile, error against the exact ground truth), then a summary per LiDAR model and
# per kind. See docs/real-data.md ("Simulated single sweeps").
#
# Usage: scripts/single-sweeps.sh [tuning|evaluation] [OUT]
#   tuning:     scene seed 1,  start seeds 1-3     (what the rule was developed on)
#   evaluation: scene seed 11, start seeds 101-103 (never looked at before the rule was fixed)
# Needs a build; about 20 min on 2 idle cores (simulation ~12 s per sweep, calibration ~5 s per
# run). MFCALIB_BIN names another binary (a copy, so that a rebuild does not pull it away).
set -euo pipefail
cd "$(dirname "$0")/.."
set_name=${1:-tuning}
out=${2:-out/single-sweeps}/$set_name
bin=${MFCALIB_BIN:-build/tools/mfcalib}
[ -x "$bin" ] || { echo "single-sweeps.sh: build first (scripts/build.sh): $bin not found" >&2; exit 1; }
case "$set_name" in
  tuning) scene_seeds=(1); start_seeds=(1 2 3) ;;
  evaluation) scene_seeds=(11); start_seeds=(101 102 103) ;;
  *) echo "single-sweeps.sh: the set is 'tuning' or 'evaluation', not '$set_name'" >&2; exit 2 ;;
esac
kinds=(office corridor lab facade street open degenerate)
models=(spin16 spin32 spin64 spin128)
mkdir -p "$out"
lines="$out/runs.txt"
: > "$lines"
for kind in "${kinds[@]}"; do
  for s in "${scene_seeds[@]}"; do
    glb="$out/scenes/$kind$s.glb"
    mkdir -p "$out/scenes"
    [ -f "$glb" ] || $bin scene "$kind" --seed "$s" -o "$glb" -q
    for model in "${models[@]}"; do
      cap="$out/captures/$kind$s-$model"
      [ -f "$cap/capture.yaml" ] || $bin simulate "$glb" -o "$cap" --lidar "$model" --time 0.1 --seed "$s" -q
      for seed in "${start_seeds[@]}"; do
        res="$out/runs/$kind$s-$model-$seed"
        "$bin" calibrate "$cap" -o "$res" -q --no-pictures --perturb-deg 3 --perturb-cm 10 --seed "$seed" \
          >/dev/null 2>&1 || true
        python3 - "$res/result.json" "$kind" "$s" "$model" "$seed" <<'PY' | tee -a "$lines"
import json, sys
f, kind, scene, model, seed = sys.argv[1:6]
try:
    r = json.load(open(f))
except (OSError, ValueError):
    print(f"{kind:10s} scene {scene:>2s} {model:7s} start {seed:>3s} | no result")
    sys.exit(0)
e = r.get("error_vs_ground_truth", {"rotation_deg": float("nan"), "translation_cm": float("nan")})
verdict = "converged" if r["converged"] else "NOT converged (" + r["failure"] + ")"
profile = r.get("verdict_profile", {}).get("profile", "?")
print(f"{kind:10s} scene {scene:>2s} {model:7s} start {seed:>3s} | {verdict:34s} {profile:12s} | "
      f"{e['rotation_deg']:.3f} deg / {e['translation_cm']:.2f} cm")
PY
      done
    done
  done
done
python3 - "$lines" <<'PY'
import re, sys
rows = []
for line in open(sys.argv[1]):
    m = re.match(r"(\S+)\s+scene\s+(\d+)\s+(\S+)\s+start\s+(\d+) \| (converged|NOT converged \((\S+)\)).*\| ([\d.na]+) deg / ([\d.na]+) cm", line)
    if m:
        rows.append((m[1], m[3], m[5] == "converged", float(m[7]), float(m[8])))
def line(name, rs):
    n = len(rs)
    conv = [r for r in rs if r[2]]
    good = [r for r in conv if r[3] <= 0.5 and r[4] <= 10.0]
    false = [r for r in conv if r[3] > 1.0 or r[4] > 20.0]
    loose = [r for r in conv if (r[3] > 0.5 or r[4] > 10.0) and not (r[3] > 1.0 or r[4] > 20.0)]
    worst = max((max(r[3] / 0.5, r[4] / 10.0) for r in conv), default=0.0)
    print(f"{name:11s} runs {n:3d} | converged {len(conv):3d} | within 0.5 deg / 10 cm {len(good):3d} ({100.0 * len(good) / max(n, 1):5.1f} %)"
          f" | converged beyond 0.5 deg / 10 cm {len(loose)} | false accepts (> 1 deg / 20 cm) {len(false)}")
print("summary (converged and within 0.5 deg / 10 cm of the truth; a false accept is converged beyond 1 deg or 20 cm)")
for m in sorted({r[1] for r in rows}):
    line(m, [r for r in rows if r[1] == m])
for k in sorted({r[0] for r in rows}):
    line(k, [r for r in rows if r[0] == k])
line("all", rows)
PY
