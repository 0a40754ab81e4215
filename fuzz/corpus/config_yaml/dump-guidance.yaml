guidance:
  # Wanted box size: sqrt(box area / frame area); forward below it, back above. Range: (0, 1].
  size_setpoint: 0.25
  # |offset| and |size ratio - 1| (or |range ratio - 1|) within this: no command on that axis (hold).
  # Range: [0, 1).
  dead_band: 0.1
  # Stereo source: wanted range to the target (median depth in its box, the rig's units, e.g. m); forward when
  # farther by more than the dead band (as a fraction), back when nearer. Frames whose range is unknown hold
  # the box size. 0: off, always the box size. Range: >= 0.
  range_setpoint: 0

# Dense disparity by semi-global matching (census 9x7 costs), for a stereo source and `aquavis stereo`.
