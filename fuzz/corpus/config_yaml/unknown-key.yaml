enhance:
  msrcr:
    sigmass: [5]
