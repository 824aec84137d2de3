name: c
identify:
  logs: [log.csv]
  holdout: 0.25
  validation_logs: [v.csv]
