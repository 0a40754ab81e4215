detect:
  every: 2
  downscale: 2
  target: nearest-center
  background:
    method: gbm
    components: 4
