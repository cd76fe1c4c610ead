format: mfcalib-capture/1
lidar_model: avia
cloud: cloud.ply
image: ../base/image.png
camera: ../base/camera.yaml
initial_extrinsic: ../base/initial.txt
