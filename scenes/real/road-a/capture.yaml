# The shared real capture road-a (see docs/real-data.md): one sweep of a 64-ring spinning LiDAR,
# recorded while driving. The files are not in this repository; the paths reach the shared data
# folder next to the clone (../shared/data/real, as the project's layout has it).
format: mfcalib-capture/1
lidar_model: spin64
cloud: ../../../../shared/data/real/pjlab-p64-road-a/cloud.pcd
image: ../../../../shared/data/real/pjlab-p64-road-a/image.jpg
camera: ../../../../shared/data/real/pjlab-p64-road-a/calib.txt
initial_extrinsic: ../../../../shared/data/real/pjlab-p64-road-a/calib.txt
# The owner's reference extrinsic, NOT ground truth: errors printed "vs ground truth" are distances to it.
ground_truth: ../../../../shared/data/real/pjlab-p64-road-a/calib.txt
integration_time_s: 0.1
