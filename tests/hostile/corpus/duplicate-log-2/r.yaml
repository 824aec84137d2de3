name: c
identify:
  logs: [../_shared/flight.csv, {path: ../_shared/flight.csv}]
  holdout: 0.25
