# The shared real capture kitti (see docs/real-data.md): frame 000001 of KITTI's object benchmark,
# one 0.1 s sweep of a Velodyne HDL-64E with camera 2's rectified image. The files are not in this
# repository; the paths reach the shared data folder next to the clone (../shared/data/real, as the
# project's layout has it). The .bin has no ring field: the rings come from its firing order.
format: mfcalib-capture/1
# The model table has no HDL-64E; spin64 (64 rings, 0.15 deg beam, 10 Hz) stands in for its beam.
lidar_model: spin64
cloud: ../../../../shared/data/real/kitti-object-000001/velodyne.bin
image: ../../../../shared/data/real/kitti-object-000001/image.png
# P2 gives the intrinsics (rectified: no distortion); R0_rect, Tr_velo_to_cam and P2's baseline
# term give camera 2's extrinsic (docs/file-formats.md, KITTI).
camera: ../../../../shared/data/real/kitti-object-000001/calib.txt
initial_extrinsic: ../../../../shared/data/real/kitti-object-000001/calib.txt
# KITTI's own target-based calibration, NOT ground truth: errors printed "vs ground truth" are distances to it.
ground_truth: ../../../../shared/data/real/kitti-object-000001/calib.txt
integration_time_s: 0.1
