track:
  tracker: fct
  kalman:
    model: ca
    gate: 6
  fct:
    features: 50
