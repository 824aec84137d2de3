name: c
identify:
  logs: [log.ulg]
  holdout: 0.25
