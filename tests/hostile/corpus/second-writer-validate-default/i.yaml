name: c
identify:
  logs: [../_shared/flight.csv]
  holdout: 0.25
