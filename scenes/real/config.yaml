# Calibrator options for real captures (mfcalib calibrate --config scenes/real/config.yaml), the same
# for every real capture. Real photographs are textured far above their noise (asphalt grain, foliage,
# JPEG blocks): the Canny threshold also follows the texture (docs/calibrator.md, image edges).
image_edges:
  texture_factor: 1.5
