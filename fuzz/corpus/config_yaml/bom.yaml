detect:
  every: 1
