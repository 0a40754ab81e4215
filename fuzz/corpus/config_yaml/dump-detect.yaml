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
