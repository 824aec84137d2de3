name: c
identify:
  logs: [log.csv]
  holdout: 0.25
