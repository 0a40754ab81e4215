stereo:
  # Smallest disparity searched (px). Range: >= 0.
  min_disparity: 0
  # Disparities searched: min_disparity .. + this - 1. Range: [1, 256].
  num_disparities: 64
  # Aggregation paths: 4 (horizontal, vertical) or 8 (and the diagonals). Range: [4, 8].
  paths: 8
  # Penalty of a one-pixel disparity step along a path (census bits). Range: [0, 8000].
  p1: 24
  # Penalty of a larger step (>= p1). Range: [0, 8000].
  p2: 150
  # g > 0: P2 * g / (g + |intensity step|) at edges, never below p1; 0: constant P2. Range: [0, 255].
  p2_gradient: 32
  # Matching cost of a disparity whose right pixel is outside the image. Range: [0, 62].
  outside_cost: 16
  # Percent: no disparity where another, not adjacent, costs less than (100 + this)% of the best.
  # Range: [0, 99].
  uniqueness: 0
  # Left-right check tolerance (whole px); -1: off. Range: [-1, 256].
  lr_max_diff: -1
  # Parabola fit of the costs around the winner (1/16 px). Range: true | false.
  subpixel: true
  # Regions of similar disparity with at most this many pixels are removed; 0: off. Range: >= 0.
  speckle_size: 0
  # Largest disparity step inside one such region (px). Range: [0, 256].
  speckle_range: 2
  # aquavis run with a stereo source: match every n-th frame (ranges and altitude on those lines only).
  # Range: >= 1.
  every: 1
  # aquavis run with a stereo source: the visual altimeter's region, x, y, w, h as fractions of the frame; its
  # median depth is the altitude. The default, the central half of the bottom quarter, is where a
  # forward-looking camera tilted down sees the seabed, clear of the target that usually sits near the centre
  # and of the left border, which has no match in the right image; for a down-looking camera use the centre.
  # Range: 4 values, each [0, 1].
  altimeter_region: [0.25, 0.75, 0.5, 0.25]
