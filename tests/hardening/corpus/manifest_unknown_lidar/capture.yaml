format: mfcalib-capture/1
lidar_model: hal9000
cloud: ../base/cloud.pcd
image: ../base/image.png
camera: ../base/camera.yaml
initial_extrinsic: ../base/initial.txt
