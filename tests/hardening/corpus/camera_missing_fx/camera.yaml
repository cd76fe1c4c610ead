format: mfcalib-camera/1
model: none
width: 64
height: 48
fy: 40
cx: 31.5
cy: 23.5
distortion: {}
