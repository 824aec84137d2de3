# The real-world scenario of the NMPC-vs-baseline paper (Drones 2023), Table 7: x = 3 sin 0.16t + 3,
# y = 3 sin 0.32t, z = 1.5 sin 0.2t + 8, psi = 0 from eta0 = (2, 0, 1, 0), with the paper's gains,
# on the model identified from the quickstart log; with and without delay compensation.
name: paper-table7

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
    - name: lissajous-table7
      duration_s: 60
      reference: {type: lissajous, x: [3, 0.16, 3], y: [3, 0.32, 0], z: [1.5, 0.2, 8], psi: 0}
      initial: {eta: [2, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin, dyn, kin-nodelay, dyn-nodelay]
      # the paper's steady-state error bounds as the repository documents them
      # (benchmarks/paper_baselines.py); shown beside quadsyn's figures, never computed with
      published:
        source: "NMPC-vs-baseline paper (Drones 2023), steady-state bounds quoted in benchmarks/paper_baselines.py"
        upper_bounds:
          kin: {steady_max_abs_error.x: 0.6, steady_max_abs_error.y: 1.0}
          dyn: {steady_max_abs_error.x: 0.3, steady_max_abs_error.y: 0.5}
