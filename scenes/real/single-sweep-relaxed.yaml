# Relaxed verdict bounds for one sweep of a spinning LiDAR: an experiment, not a default. On simulated
# sweeps they accept only good poses; on the real road-b they accept wrong ones (docs/real-data.md).
# Used by scripts/real-data.sh and scripts/spin-sweeps.sh.
min_matches: 40
min_match_fraction: 0.2
max_sigma_translation_cm: 10
max_sigma_rotation_deg: 0.3
