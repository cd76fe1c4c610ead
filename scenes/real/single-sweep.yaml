# Verdict bounds for one sweep of a spinning LiDAR (docs/real-data.md), on top of the defaults.
# A sweep has a few hundred edge points in the camera's view, most of road-b's in trees and fences
# with no counterpart in the image, so far fewer match than in a 30 s Livox capture; its vertical
# (or forward) translation is held more weakly than the rest; and it determines the pose to about
# 0.5 deg / 10 cm, not better: runs that fit about as well within that are reported as the spread
# (equally_good_runs), not as a rival alignment. Used by scripts/real-data.sh and
# scripts/spin-sweeps.sh. An experiment measured on one clean real sweep: not a default.
fine:
  min_matches: 40
verdict:
  min_match_fraction: 0.2
  weak_sigma_translation_cm: 2
choice:
  ambiguity_rotation_deg: 0.5
  ambiguity_translation_cm: 10
