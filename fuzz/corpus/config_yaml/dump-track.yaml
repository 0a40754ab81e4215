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
