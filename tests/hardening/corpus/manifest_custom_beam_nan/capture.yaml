format: mfcalib-capture/1
lidar_model: custom
cloud: ../base/cloud.pcd
image: ../base/image.png
camera: ../base/camera.yaml
initial_extrinsic: ../base/initial.txt
beam: {divergence_vertical_deg: .nan, divergence_horizontal_deg: 0.1}
