# The shared real capture road-b (see docs/real-data.md): one sweep of a 64-ring spinning LiDAR
# (ASCII PCD, no ring field). Its intrinsics file states 1920x1080; the image is 1920x1200.
format: mfcalib-capture/1
lidar_model: spin64
cloud: ../../../../shared/data/real/pjlab-p64-road-b/0.pcd
image: ../../../../shared/data/real/pjlab-p64-road-b/0.png
camera: ../../../../shared/data/real/pjlab-p64-road-b/center_camera-intrinsic.json
initial_extrinsic: ../../../../shared/data/real/pjlab-p64-road-b/top_center_lidar-to-center_camera-extrinsic.json
# The owner's reference extrinsic, NOT ground truth: errors printed "vs ground truth" are distances to it.
# OpenCalib's README calls this file the manual tool's initial value (docs/real-data.md).
ground_truth: ../../../../shared/data/real/pjlab-p64-road-b/top_center_lidar-to-center_camera-extrinsic.json
integration_time_s: 0.1
