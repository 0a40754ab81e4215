stereo:
  num_disparities: 64
  altimeter_region: [0.25, 0.75, 0.5, 0.25]
  subpixel: false
