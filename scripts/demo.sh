#!/usr/bin/env bash
# The README's main-job command: install dependencies, build, then run the embedded default job:
# simulate a bundled scene, calibrate it from a perturbed initial guess, print the error against
# the ground truth and write the overlays. Output goes to out/demo/ (override with DEMO_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/tools/mfcalib demo -o "${DEMO_OUT:-out/demo}" "$@"
