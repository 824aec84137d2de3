name: c
identify:
  logs: [../_shared/flight.csv]
  holdout: 0.25
  fields: {trajectory_setpoint: {vx: 3}}
