# aquavis configuration: every parameter of every stage (aquavis config --dump).
# Every key is optional; a key left out keeps its default. Load it with aquavis run --config FILE;
# command-line options override the file. Unknown keys and values outside their range are errors.

# Underwater enhancement of every frame (MSRCR: multi-scale retinex with colour restoration).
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
detect:
  # Idle mode: run the detector on every n-th frame (the others report no regions). Range: >= 1.
  every: 1
  # Idle mode: detect on the frame reduced by this integer factor (area mean); regions are mapped back to full
  # size. Range: [1, 8].
  downscale: 2
  # Which region is the target: the largest, the one nearest the image centre, the one nearest the previous
  # target. Range: largest | nearest-center | nearest-previous.
  target: largest
  # Global-change guard: above this share of foreground pixels the frame reports no regions and the model
  # re-learns; 1 = off. Range: (0, 1].
  global_change_fraction: 0.5
  # The per-pixel background model.
  background:
    # gmm: adaptive Gaussian mixture (KaewTraKulPong & Bowden); gbm: one Gaussian per pixel. Range: gmm | gbm.
    method: gmm
    # K: Gaussian components per pixel (gmm). Range: [3, 5].
    components: 3
    # A pixel matches a component within this many standard deviations. Range: (0, 10].
    match_sigmas: 2.5
    # T: the background is the first components whose weights pass this share. Range: (0, 1).
    background_ratio: 0.3
    # Warm start: learning rate 1 / min(n, history) (frames). Range: >= 1.
    history: 30
    # < 0: the warm-start rule; 0: frozen model; > 0: this fixed rate per frame. Range: <= 1.
    learning_rate: -1
    # Standard deviation of a new component (grey levels). Range: (0, 255].
    initial_sigma: 10
    # Floor of a component's standard deviation (grey levels; <= initial_sigma). Range: (0, 255].
    min_sigma: 10
    # Weight of a component that replaces the least probable one. Range: (1e-06, 1).
    initial_weight: 0.05
    # gbm: foreground pixels learn at the learning rate times this (absorbs slow changes). Range: [0, 1].
    foreground_rate_factor: 0.1
    # Re-label foreground shadows (MOG2's test): a darker copy of a background component, brightness ratio in
    # [shadow_tau, 1] and colour distortion within match_sigmas, gets shadow_label. Range: true | false.
    shadows: false
    # Shadows: the darkest shadow, as a share of the background's brightness (MOG2's tau). Range: (0, 1).
    shadow_tau: 0.5
    # Shadows: the mask value of a shadow pixel (0: background; 127: OpenCV's shadow value). Regions take 255
    # only. Range: 0 | 127.
    shadow_label: 0
  # Post-processing of the foreground mask.
  regions:
    # 3x3 binary morphology passes in order: e erodes, d dilates ("ed" opening, "de" closing, "" none).
    # Range: e and d, at most 16.
    morphology: "deed"
    # Regions (8-connected) smaller than this are dropped (full-frame pixels). Range: >= 1.
    min_area: 40
    # Also clear the dropped regions from the mask (what --masks writes and CDnet scoring reads); false keeps
    # them in the mask. Range: true | false.
    mask_min_area: true

# The wake rule: when to leave detect mode and start the tracker.
wake:
  # The target must be found on this many detection frames in a row... Range: >= 1.
  frames: 3
  # ...with at least this area (full-frame pixels). Range: >= 1.
  area: 100

# Track mode: the tracker, started from the detected box at full resolution.
track:
  # fct: the fast compressive tracker; siam: the SiamRPN-style tracker (hand-made features or an ONNX
  # backbone); nano: NanoTrack v2's trained weights (the learned tracker; track.nano.engine runs it). fct and
  # siam use track.kalman; all use track.state.max_predicted. Range: fct | siam | nano.
  tracker: nano
  # Back to detect mode when the track overlaps no moving region for this many frames in a row; 0 = no check.
  # Range: >= 0.
  verify_frames: 3
  # The fast compressive tracker (Zhang, Zhang & Yang 2014).
  fct:
    # m: random Haar-like features. Range: [1, 256].
    features: 100
    # Fewest rectangles per feature (<= max_rects). Range: [1, 4].
    min_rects: 2
    # Most rectangles per feature. Range: [1, 4].
    max_rects: 4
    # Seed of the measurement matrix and the sampling. Range: [0, 4294967295].
    seed: 1
    # Training positives: offsets closer than this (px). Range: >= 1.
    positive_radius: 4
    # Training negatives: offsets from this (px)... Range: >= 0.
    negative_inner: 8
    # ...to below this (px; > negative_inner). Range: [1, 200].
    negative_outer: 30
    # Most training negatives per frame. Range: >= 1.
    max_negatives: 100
    # lambda: weight of the old classifier in each update. Range: [0, 1).
    learning_rate: 0.85
    # Coarse search radius (px)... Range: [1, 200].
    coarse_radius: 25
    # ...at this step (px). Range: >= 1.
    coarse_step: 4
    # Fine search radius around the coarse best (px)... Range: [1, 200].
    fine_radius: 10
    # ...at this step (px). Range: >= 1.
    fine_step: 1
    # Floor of a feature's standard deviation (feature units). Range: > 0.
    min_sigma: 1
  # The SiamRPN-style tracker (Li et al. 2018): feature maps of an exemplar and a search crop, up-channel
  # correlation, SiamRPN's proposal selection.
  siam:
    # Template maps: this many cells a side (8 x 8 samples each). Range: [4, 32].
    exemplar_cells: 16
    # Search maps: this many cells a side (> exemplar_cells). Range: [5, 64].
    search_cells: 32
    # Exemplar side sqrt((w + p)(h + p)) with p = context (w + h). Range: [0, 4].
    context: 0.5
    # Anchors: width / height ratios at the target's area. Range: 1 to 12 values, each > 0.
    anchor_ratios: [0.33, 0.5, 1, 2, 3]
    # Background kernels: crops displaced by this share of the exemplar side. Range: (0, 2].
    background_offset: 0.5
    # The kernels see the target's box widened by this many cells. Range: >= 0.
    mask_margin: 2
    # Scale/aspect change penalty exp(-(change - 1) k). Range: >= 0.
    penalty_k: 0.05
    # Weight of the cosine window against the penalised class score. Range: [0, 1].
    window_influence: 0.4
    # Size smoothing: share of the new size taken. Range: [0, 1].
    size_rate: 0.3
    # Regression: at most this many cells of sub-cell shift... Range: > 0.
    max_shift: 1
    # ...and this relative size change a frame. Range: [0, 1).
    max_scale_step: 0.1
    # Proposals overlapping a better one by more than this are suppressed. Range: (0, 1].
    nms_iou: 0.3
    # Best penalised proposals that NMS looks at. Range: >= 1.
    nms_candidates: 30
    # Template refresh weight on a confident frame; 0: never. Range: [0, 1].
    refresh_rate: 0.01
    # At most one refresh every this many frames, with the decay of that many per-frame refreshes.
    # Range: >= 1.
    refresh_interval: 5
    # A frame is confident from this class score... Range: any finite number.
    refresh_score: 0.5
    # ...when its best other proposal scores below this times the best. Range: >= 0.
    distractor_ratio: 0.9
    # Below this class score a frame is predicted. Range: any finite number.
    min_score: 0.2
    # ONNX backbone (trained weights) run by OpenCV DNN in place of the hand-made features; "": hand-made
    # features. Range: a file path or "".
    backbone_onnx: ""
  # The learned Siamese tracker: NanoTrack v2 (trained weights, run by OpenCV DNN or aquavis's kernels) with
  # its published tracking procedure; the defaults are the model's own (docs/nano.md).
  nano:
    # Template side sqrt((w + p)(h + p)) with p = context (w + h). Range: [0, 4].
    context: 0.5
    # Weight of the cosine window against the penalised score. Range: [0, 1].
    window_influence: 0.49
    # Scale/aspect change penalty exp(-(r_c s_c - 1) k). Range: >= 0.
    penalty_k: 0.15
    # Size smoothing: penalty x score x this share of the new size is taken. Range: [0, 1].
    size_rate: 0.385
    # The box's width and height stay at least this (px). Range: [1, 1000].
    min_size: 10
    # Below this score (softmax, 0..1) a frame is predicted. Range: [0, 1].
    min_score: 0.2
    # A folder with nanotrack_backbone*.onnx and nanotrack_head*.onnx (a head OpenCV 4.6 refuses is prepared
    # with python3-onnx); "": the shipped NanoTrack v2. Range: a folder or "".
    model: ""
    # Who runs the networks: aquavis: aquavis's conv2d / squeeze-excite / xcorr kernels on the tracker's
    # device (any backend); opencv: OpenCV DNN on the host CPU; auto: aquavis (the faster on every backend
    # measured). Range: auto | opencv | aquavis.
    engine: auto
  # Motion prediction of the target's centre (time in frames).
  kalman:
    # imm: constant velocity mixed with holding still (follows steady motion, falls back to the last position
    # on erratic motion); cv: constant velocity; ca: constant acceleration (the amphibious-robot paper); off:
    # search around the last position. Range: cv | ca | imm | off.
    model: "off"
    # q: spectral density of the white acceleration (cv, imm) or jerk (ca) (px^2/frame^k). Range: > 0.
    process_noise: 3
    # r: variance of a measured position (px^2); imm: also the variance of the still model's random step.
    # Range: > 0.
    measurement_noise: 25
    # imm: the still model's step variance follows the measured steps (weight of the newest; 0: stays r). For
    # low frame rates. Range: [0, 1].
    still_step_rate: 0.1
    # fct: search at the prediction only while the moving model's normalised innovation (chi-square, 2 dof) is
    # at most this, on the last frame and on average; else at the last position. 0: always at the prediction.
    # Range: [0, 1000].
    gate: 0
  # Tracking, predicted and lost: the tracker's state from its confidence.
  state:
    # Below this confidence (score / typical score) a frame is predicted; 0: when the best candidate looks
    # like background. Range: [0, 10).
    min_confidence: 0
    # Weight of the newest frame in the typical score (exponential mean). Range: (0, 1].
    confidence_memory: 0.1
    # Predicted frames in a row before the target is lost (and the pipeline goes back to detect mode).
    # Range: >= 0.
    max_predicted: 10

# Steering from the track box, as the small AUV does it.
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
