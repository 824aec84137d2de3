# Quickstart: identify the velocity-input model from the project's own simulated flight log
# (data/quickstart_flight.csv: square-wave velocity commands flown on the high-fidelity plant, the
# M100-class rigid body behind its inner velocity loop, by `quadsyn simulate-log` through
# data/make_quickstart_log.py), hold out the last quarter; synthesize the paper's kinematic and
# dynamic-compensation controllers and fly them on the paper's Table 2 Lissajous, on the
# identified model and on the high-fidelity plant the log came from.
name: quickstart
vehicle: {dx: 0.0, dy: 0.0}

simulate_log:
  out: ../data/quickstart_flight.csv
  plant: {type: rigid_body, interface: velocity, airframe: m100}
  excitation: {type: square_wave, amplitude: [0.7, 0.7, 0.5, 1.0], hold_s: [2, 5]}
  duration_s: 60
  rate_hz: 30
  jitter: 0.1                   # the logging interval spreads +-10 % (uniform)
  noise: {velocity_std_mps: 0.02, yaw_rate_std_rps: 0.01}
  seed: 7

identify:
  logs: [../data/quickstart_flight.csv]
  holdout: 0.25
  format: auto
  time: measured
  structure: diagonal
  filter_lambda: 1.0
  delay: auto
  refine: output_error

synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: dyn, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1], K4: [1, 1, 1, 1]}

validate:
  dt: 0.01
  scenarios:
    - name: lissajous
      duration_s: 30
      reference: {type: lissajous, x: [3, 0.4, 3], y: [3, 0.8, 0], z: [1.5, 0.2, 8], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin, dyn]
    - name: lissajous-rigid-body
      duration_s: 30
      reference: {type: lissajous, x: [3, 0.4, 3], y: [3, 0.8, 0], z: [1.5, 0.2, 8], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: {type: rigid_body, interface: velocity, airframe: m100}
      controllers: [kin, dyn]
