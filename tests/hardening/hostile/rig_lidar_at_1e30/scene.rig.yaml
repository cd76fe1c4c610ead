lidar:
  translation: [1e30, 0, 0]
