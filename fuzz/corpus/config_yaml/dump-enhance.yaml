enhance:
  # Enhance the frames; false feeds the raw frames to detection and tracking. Range: true | false.
  enabled: true
  # MSRCR parameters.
  msrcr:
    # Gaussian scales of the retinex (px; the spherical robot's values at 320x240).
    # Range: 1 to 8 values, each (0, 10000].
    sigmas: [5, 24, 48]
    # Colour balance (output balance): percent of pixels saturated to black (low + high < 100).
    # Range: [0, 100).
    low_clip_percent: 1
    # Colour balance (output balance): percent of pixels saturated to white. Range: [0, 100).
    high_clip_percent: 1
    # Colour restoration: CRF_c = ln(alpha * I_c) - ln(sum_k I_k). Range: [1, 1000].
    alpha: 125
    # How the retinex values become pixels: simplest colour balance, or gain * v + offset.
    # Range: balance | gain.
    output: balance
    # Gain of output gain. Range: any finite number.
    gain: 32
    # Offset of output gain (grey levels). Range: any finite number.
    offset: 128
    # Grey-only MSR (the FPGA core's path): no colour restoration, one channel out. Range: true | false.
    gray: false
    # When > 0, the sigmas are multiplied by frame width / this width (px); 0: used as given. Range: >= 0.
    sigma_reference_width: 0
    # Extended-box passes per direction approximating each Gaussian. Range: [1, 6].
    box_passes: 3

# Moving-target detection: background model, 3x3 morphology, connected regions. It looks for the target in
# detect mode (the idle mode) and keeps running in track mode to verify the track.
