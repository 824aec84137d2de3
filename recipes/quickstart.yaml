# Quickstart: identify the velocity-input model from the project's own synthetic flight log
# (data/quickstart_flight.csv, made by data/make_quickstart_log.py), hold out the last quarter.
name: quickstart
vehicle: {dx: 0.0, dy: 0.0}

identify:
  logs: [../data/quickstart_flight.csv]
  holdout: 0.25
  format: auto
  time: measured
  structure: diagonal
  filter_lambda: 1.0
  delay: auto
  refine: output_error
