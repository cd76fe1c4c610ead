#!/usr/bin/env bash
# Simulated single sweeps of a spinning LiDAR (spin64, 0.1 s) in four street arrangements
# (`mfcalib scene street --seed 1..4`: the same rig, so the same T_camera_lidar), calibrated one by
# one and jointly, from 5 starts at exactly 3 deg / 10 cm, with the verdict profile chosen from the
# captures ("auto": one sweep gets the single-sweep profile, four together the default bounds) and
# with the default bounds forced ("strict": verdict_profile.choice accumulated). One line per run:
# verdict, error against the exact ground truth, and the Hessian 1-sigma of the translation
# (camera x, y, z).
# See docs/real-data.md.
# Usage: scripts/spin-sweeps.sh [OUT]   (needs a build; ~2 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/spin-sweeps}
bin=build/tools/mfcalib
[ -x "$bin" ] || { echo "spin-sweeps.sh: build first (scripts/build.sh): $bin not found" >&2; exit 1; }
mkdir -p "$out"
caps=()
for s in 1 2 3 4; do
  [ -f "$out/street$s.glb" ] || $bin scene street --seed "$s" -o "$out/street$s.glb" -q
  [ -f "$out/spin$s/capture.yaml" ] || $bin simulate "$out/street$s.glb" -o "$out/spin$s" --lidar spin64 --time 0.1 -q
  caps+=("$out/spin$s")
done
summary() {  # result.json -> one line
  python3 - "$1" <<'PY'
import json, math, sys
r = json.load(open(sys.argv[1]))
e, c = r["error_vs_ground_truth"], r["covariance"]["matrix"]
s = [math.sqrt(max(0.0, c[3 + i][3 + i])) * 100 for i in range(3)]
verdict = "converged" if r["converged"] else "NOT converged (" + r["failure"] + ")"
print(f"{verdict:32s} error {e['rotation_deg']:.3f} deg / {e['translation_cm']:.2f} cm   1-sigma t {s[0]:.2f} {s[1]:.2f} {s[2]:.2f} cm")
PY
}
printf 'verdict_profile: {choice: accumulated}\n' > "$out/strict.yaml"
for cfg in strict auto; do
  extra=()
  [ "$cfg" = strict ] && extra=(--config "$out/strict.yaml")
  for set in 1 2 3 4 joint; do
    if [ "$set" = joint ]; then use=("${caps[@]}"); else use=("${caps[$((set - 1))]}"); fi
    for seed in 1 2 3 4 5; do
      res="$out/runs/$cfg-$set-$seed"
      "$bin" calibrate "${use[@]}" -o "$res" -q --no-pictures --perturb-deg 3 --perturb-cm 10 --seed "$seed" \
        "${extra[@]}" >/dev/null 2>&1 || true
      printf '%-8s sweeps %-6s seed %s | %s\n' "$cfg" "$set" "$seed" "$(summary "$res/result.json")"
    done
  done
done
