track:
  tracker: ~
