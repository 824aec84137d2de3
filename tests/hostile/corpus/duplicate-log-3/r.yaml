name: c
identify:
  logs: [../_shared/flight.csv]
  holdout: 0.25
  validation_logs: [../_shared/../_shared/flight.csv]
