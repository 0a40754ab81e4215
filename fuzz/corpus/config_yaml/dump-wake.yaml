wake:
  # The target must be found on this many detection frames in a row... Range: >= 1.
  frames: 3
  # ...with at least this area (full-frame pixels). Range: >= 1.
  area: 100

# Track mode: the tracker, started from the detected box at full resolution.
