detect:
  downscale: 99
