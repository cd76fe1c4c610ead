#!/usr/bin/env bash
# The real-capture study of docs/real-data.md: each shared capture (scenes/real/*) calibrated from its
# reference extrinsic and from 10 starts perturbed by exactly 3 deg / 10 cm (seeds 1-10), with the
# default options. Prints one line per run; results in OUT/<capture>/<seed>/.
# Usage: scripts/real-data.sh [OUT]   (needs ../shared/data/real next to the clone, and a build)
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/real-data}
bin=build/tools/mfcalib
[ -x "$bin" ] || { echo "real-data.sh: build first (scripts/build.sh): $bin not found" >&2; exit 1; }
for cap in road-a road-b; do
  dir=scenes/real/$cap
  if ! $bin info -q "$dir" >/dev/null 2>&1; then
    echo "real-data.sh: $dir: the shared capture is not readable (is ../shared/data/real present?)" >&2
    exit 1
  fi
  for seed in 0 1 2 3 4 5 6 7 8 9 10; do
    args=()
    [ "$seed" != 0 ] && args=(--perturb-deg 3 --perturb-cm 10 --seed "$seed")
    log=$($bin calibrate "$dir" -o "$out/$cap/$seed" --config scenes/real/config.yaml "${args[@]}" 2>&1)
    verdict=$(grep -E '^(converged|NOT CONVERGED)' <<<"$log" | head -1 | cut -c1-90)
    err=$(grep -E '^vs ground truth' <<<"$log" | sed 's/vs ground truth: //')
    printf '%s seed %2s | %s | vs reference: %s\n' "$cap" "$seed" "$verdict" "$err"
  done
done
