image_width: 64
image_height: 48
camera_matrix:
  rows: 3
  cols: 2
  data: [40, 0, 31.5, 0, 40, 23.5]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0, 0, 0, 0, 0]
