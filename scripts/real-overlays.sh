#!/usr/bin/env bash
# The overlay figures of docs/real-data.md (docs/figures/real/), from the shared real captures:
#  - road-a: the edges at the reference next to the last pose of the run started there;
#  - road-b: the zebra crossing, the car and the fences at the reference next to the result of the
#    run started there, and a crop around the yellow centre line, at the reference next to the
#    paint-only run's last pose.
# Every run uses scenes/real/config.yaml; the single-sweep verdict profile is chosen from the capture.
# The images are reduced derivatives of the OpenCalib captures (Apache-2.0, see
# ../shared/data/real/README.md). Needs a build, ../shared/data/real and oiiotool (openimageio-tools).
# Usage: scripts/real-overlays.sh [WORK_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-out/real-overlays}
bin=build/tools/mfcalib
[ -x "$bin" ] || { echo "real-overlays.sh: build first (scripts/build.sh): $bin not found" >&2; exit 1; }
command -v oiiotool >/dev/null || { echo "real-overlays.sh: needs oiiotool (apt-get install openimageio-tools)" >&2; exit 1; }
mkdir -p "$work" docs/figures/real
# Runs that do not converge exit non-zero; their last poses are drawn all the same.
"$bin" calibrate scenes/real/road-a -o "$work/road-a" --config scenes/real/config.yaml -q || true
"$bin" calibrate scenes/real/road-b -o "$work/road-b-all" --config scenes/real/config.yaml -q || true
"$bin" calibrate scenes/real/road-b -o "$work/road-b" --config scenes/real/config.yaml --edges int -q || true
oiiotool "$work/road-a/overlay_edges_initial.png" --resize 800x500 -o "$work/a_ref.png"
oiiotool "$work/road-a/overlay_edges_final.png" --resize 800x500 -o "$work/a_res.png"
oiiotool "$work/a_ref.png" "$work/a_res.png" --mosaic:pad=10 2x1 --compression jpeg:85 \
  -o docs/figures/real/road-a_reference_vs_single_seed0.jpg
oiiotool "$work/road-b-all/overlay_edges_initial.png" --cut 1200x560+360+420 -o "$work/b_all_ref.png"
oiiotool "$work/road-b-all/overlay_edges_final.png" --cut 1200x560+360+420 -o "$work/b_all_res.png"
oiiotool "$work/b_all_ref.png" "$work/b_all_res.png" --mosaic:pad=10 1x2 --compression jpeg:85 \
  -o docs/figures/real/road-b_reference_vs_single_seed0.jpg
oiiotool "$work/road-b/overlay_edges_initial.png" --cut 300x500+830+700 -o "$work/b_ref.png"
oiiotool "$work/road-b/overlay_edges_final.png" --cut 300x500+830+700 -o "$work/b_res.png"
oiiotool "$work/b_ref.png" "$work/b_res.png" --mosaic:pad=10 2x1 --compression jpeg:85 \
  -o docs/figures/real/road-b_centre_line_reference_vs_paint.jpg
echo "wrote docs/figures/real/road-a_reference_vs_single_seed0.jpg, road-b_reference_vs_single_seed0.jpg and road-b_centre_line_reference_vs_paint.jpg"
