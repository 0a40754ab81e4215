enhance:
  enabled: off
