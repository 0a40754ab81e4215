enhance:
  msrcr:
    sigmas: [[1], [2]]
