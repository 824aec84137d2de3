name: c
identify:
  logs: [log.mat]
  holdout: 0.25
