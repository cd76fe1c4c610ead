#!/usr/bin/env bash
# The real-capture study of docs/real-data.md. Each shared capture (scenes/real/*) is calibrated
# with the one configuration scenes/real/config.yaml (the verdict profile is chosen from the
# capture) from its reference extrinsic (seed 0), from 10 starts perturbed by exactly 3 deg / 10 cm
# with the tuning seeds 1-10, and from 10 more with the evaluation seeds 101-110:
#  - "default": scenes/real/config.yaml;
#  - "strict": the same with the default bounds forced (verdict_profile.choice: accumulated), from
#    the reference only;
#  - "paint": intensity (paint) edges only, from the reference.
# Prints one line per run and a summary per capture; results in OUT/<pass>/<capture>/<seed>/.
# Usage: scripts/real-data.sh [OUT]   (needs ../shared/data/real next to the clone, and a build)
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/real-data}
bin=build/tools/mfcalib
[ -x "$bin" ] || { echo "real-data.sh: build first (scripts/build.sh): $bin not found" >&2; exit 1; }
mkdir -p "$out"
printf 'verdict_profile: {choice: accumulated}\n' | cat scenes/real/config.yaml - > "$out/strict.yaml"
lines="$out/runs.txt"
: > "$lines"
run() {  # pass capture seed args...
  local pass=$1 cap=$2 seed=$3
  shift 3
  local log verdict err
  log=$($bin calibrate "scenes/real/$cap" -o "$out/$pass/$cap/$seed" --no-pictures "$@" 2>&1)
  verdict=$(grep -E '^(converged|NOT CONVERGED)' <<<"$log" | head -1 | cut -c1-90)
  err=$(grep -E '^vs ground truth' <<<"$log" | sed 's/vs ground truth: //')
  # Per camera axis: the result's (or last pose's) T_camera_lidar translation minus the reference's,
  # which is where the seed-0 run of the default pass started; and the verdict profile used.
  axes=$(python3 - "$out/$pass/$cap/$seed/result.json" "$out/default/$cap/0/result.json" <<'PY'
import json, sys
try:
    r, r0 = (json.load(open(f)) for f in sys.argv[1:3])
    T = (r.get("extrinsic") or r["last_pose_not_a_result"])["T_camera_lidar"]
    R = r0["initial"]["T_camera_lidar"]
    print("; t - t_ref (camera x y z) " + " ".join("%+.1f" % (100 * (T[i][3] - R[i][3])) for i in range(3)) +
          " cm; profile " + r.get("verdict_profile", {}).get("profile", "?"))
except (OSError, KeyError, ValueError):
    pass
PY
)
  printf '%-7s %s seed %3s | %s | vs reference: %s%s\n' "$pass" "$cap" "$seed" "$verdict" "$err" "$axes" | tee -a "$lines"
}
for cap in road-a road-b kitti; do
  if ! $bin info -q "scenes/real/$cap" >/dev/null 2>&1; then
    echo "real-data.sh: scenes/real/$cap: the shared capture is not readable (is ../shared/data/real present?)" >&2
    exit 1
  fi
  for seed in 0 1 2 3 4 5 6 7 8 9 10 101 102 103 104 105 106 107 108 109 110; do
    args=(--config scenes/real/config.yaml)
    [ "$seed" != 0 ] && args+=(--perturb-deg 3 --perturb-cm 10 --seed "$seed")
    run default "$cap" "$seed" "${args[@]}"
  done
  run strict "$cap" 0 --config "$out/strict.yaml"
  run paint "$cap" 0 --config scenes/real/config.yaml --edges int
done
python3 - "$lines" <<'PY'
import re, sys
runs = {}
for line in open(sys.argv[1]):
    m = re.match(r"default (\S+) seed\s+(\d+) \| (converged|NOT CONVERGED \((\S+)\)).*(?:result|last pose) ([\d.]+) deg / ([\d.]+) cm", line)
    if m:
        runs.setdefault(m[1], []).append((int(m[2]), m[3] == "converged", float(m[5]), float(m[6])))
print("summary, 10 starts at 3 deg / 10 cm per seed set (converged; within 0.5 deg / 10 cm of the reference):")
for cap, rs in runs.items():
    for name, lo, hi in (("tuning 1-10", 1, 10), ("evaluation 101-110", 101, 110)):
        s = [r for r in rs if lo <= r[0] <= hi]
        conv = [r for r in s if r[1]]
        good = [r for r in conv if r[2] <= 0.5 and r[3] <= 10.0]
        print(f"  {cap:7s} {name:19s}: {len(conv):2d} converged, {len(good):2d} converged within the bound, "
              f"{len(conv) - len(good)} converged beyond it")
PY
