# Calibrator options for real captures (mfcalib calibrate --config scenes/real/config.yaml), the same
# for every real capture: no per-capture settings. Real photographs are textured far above their
# noise (asphalt grain, foliage, JPEG blocks): the Canny threshold also follows the texture
# (docs/calibrator.md, image edges). The verdict's profile is chosen from each capture (one sweep
# of a spinning LiDAR: single_sweep; docs/calibrator.md, "Verdict profile"), so it is not set here.
image_edges:
  texture_factor: 1.5
