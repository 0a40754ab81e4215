enhance:
  enabled: true
  msrcr:
    sigmas: [5, 24, 48]
    alpha: 125
    output: gain
