format: mfcalib-capture/1
lidar_model: avia
cloud: ../base/cloud.pcd
image: ../base/image.png
camera: ../base/camera.yaml
initial_extrinsic: initial.yaml
