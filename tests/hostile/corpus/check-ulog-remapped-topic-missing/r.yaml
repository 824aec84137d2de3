name: c
identify:
  logs:
    - path: log.ulg
      topics: {trajectory_setpoint: my_setpoint}
  holdout: 0.25
