detect:
  every: two
