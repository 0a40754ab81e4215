detect:
  every: 2
  every: 3
