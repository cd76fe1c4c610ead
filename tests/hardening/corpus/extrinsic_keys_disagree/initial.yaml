T_camera_lidar: [0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1]
translation: {x: 1, y: 0, z: 0}
quaternion: {w: 0.5, x: 0.5, y: -0.5, z: 0.5}
