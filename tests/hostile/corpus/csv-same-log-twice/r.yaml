name: c
identify:
  logs: [log.csv, copy.csv]
  holdout: 0.25
