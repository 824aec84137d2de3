# The simulation scenario of "A Comparative Study between NMPC and Baseline Feedback Controllers
# for UAV Trajectory Tracking" (Drones 2023), Table 2: the Lissajous x = 3 sin 0.4t + 3,
# y = 3 sin 0.8t, z = 1.5 sin 0.2t + 8, psi = 0 from eta0 = (0, 0, 1, 0), mu0 = 0, with the paper's
# gains K1 = I, K2 = diag(2, 2, 2, 10), K3 = K4 = I, on the model identified from the quickstart log.
# Each controller is flown with delay compensation (the default) and without it.
name: paper-table2

identify:
  logs: [../data/quickstart_flight.csv]
  holdout: 0.25

synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: dyn, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1], K4: [1, 1, 1, 1]}
    - {name: kin-nodelay, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10],
       delay_compensation: none}
    - {name: dyn-nodelay, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1],
       K4: [1, 1, 1, 1], delay_compensation: none}

validate:
  dt: 0.01
  scenarios:
    - name: lissajous-table2
      duration_s: 30
      reference: {type: lissajous, x: [3, 0.4, 3], y: [3, 0.8, 0], z: [1.5, 0.2, 8], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin, dyn, kin-nodelay, dyn-nodelay]
