guidance:
  dead_band: .nan
