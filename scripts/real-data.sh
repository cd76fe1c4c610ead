#!/usr/bin/env bash
# The real-capture study of docs/real-data.md. Each shared capture (scenes/real/*) is calibrated from
# its reference extrinsic (seed 0) and from 10 starts perturbed by exactly 3 deg / 10 cm (seeds 1-10):
#  - "default": the options of scenes/real/config.yaml;
#  - "single": the same plus the single-sweep verdict profile of scenes/real/single-sweep.yaml;
#  - "paint": the single-sweep options, intensity (paint) edges only, from the reference.
# Prints one line per run; results in OUT/<pass>/<capture>/<seed>/.
# Usage: scripts/real-data.sh [OUT]   (needs ../shared/data/real next to the clone, and a build)
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/real-data}
bin=build/tools/mfcalib
[ -x "$bin" ] || { echo "real-data.sh: build first (scripts/build.sh): $bin not found" >&2; exit 1; }
mkdir -p "$out"
cat scenes/real/config.yaml scenes/real/single-sweep.yaml > "$out/single.yaml"
run() {  # pass capture seed args...
  local pass=$1 cap=$2 seed=$3
  shift 3
  local log verdict err
  log=$($bin calibrate "scenes/real/$cap" -o "$out/$pass/$cap/$seed" --no-pictures "$@" 2>&1)
  verdict=$(grep -E '^(converged|NOT CONVERGED)' <<<"$log" | head -1 | cut -c1-90)
  err=$(grep -E '^vs ground truth' <<<"$log" | sed 's/vs ground truth: //')
  # Per camera axis: the result's (or last pose's) T_camera_lidar translation minus the reference's,
  # which is where the seed-0 run of the pass started.
  axes=$(python3 - "$out/$pass/$cap/$seed/result.json" "$out/$pass/$cap/0/result.json" <<'PY'
import json, sys
try:
    r, r0 = (json.load(open(f)) for f in sys.argv[1:3])
    T = (r.get("extrinsic") or r["last_pose_not_a_result"])["T_camera_lidar"]
    R = r0["initial"]["T_camera_lidar"]
    print("; t - t_ref (camera x y z) " + " ".join("%+.1f" % (100 * (T[i][3] - R[i][3])) for i in range(3)) + " cm")
except (OSError, KeyError, ValueError):
    pass
PY
)
  printf '%-7s %s seed %2s | %s | vs reference: %s%s\n' "$pass" "$cap" "$seed" "$verdict" "$err" "$axes"
}
for cap in road-a road-b; do
  if ! $bin info -q "scenes/real/$cap" >/dev/null 2>&1; then
    echo "real-data.sh: scenes/real/$cap: the shared capture is not readable (is ../shared/data/real present?)" >&2
    exit 1
  fi
  for pass in default single; do
    cfg=scenes/real/config.yaml
    [ "$pass" = single ] && cfg="$out/single.yaml"
    for seed in 0 1 2 3 4 5 6 7 8 9 10; do
      args=(--config "$cfg")
      [ "$seed" != 0 ] && args+=(--perturb-deg 3 --perturb-cm 10 --seed "$seed")
      run "$pass" "$cap" "$seed" "${args[@]}"
    done
  done
  run paint "$cap" 0 --config "$out/single.yaml" --edges int
done
