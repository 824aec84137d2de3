# The simulation scenario of "A Comparative Study between NMPC and Baseline Feedback Controllers
# for UAV Trajectory Tracking" (Drones 2023), Table 2: the Lissajous x = 3 sin 0.4t + 3,
# y = 3 sin 0.8t, z = 1.5 sin 0.2t + 8, psi = 0 from eta0 = (0, 0, 1, 0), mu0 = 0, with the paper's
# gains K1 = I, K2 = diag(2, 2, 2, 10), K3 = K4 = I, on the model identified from the quickstart log.
# Each baseline is flown with delay compensation (the default) and without it; the
# Lyapunov-constrained NMPC (eq. 34-44) with the feedforward input cost (default) and with the
# paper's absolute input cost, its Lyapunov constraint built on the dynamic compensation `dyn`.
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
    - name: nmpc
      type: lyapunov_nmpc
      horizon_s: 1.0
      steps: 20
      Q: [2, 2, 2, 10]              # on eta error (x, y, z, psi)
      R: [0.1, 0.1, 0.1, 0.1]       # on mu_ref - feedforward
      u_min: [-3.5, -3.5, -3, -11.5]
      u_max: [3.5, 3.5, 3, 11.5]
      du_max: [0.5, 0.5, 0.5, 2.0]  # per control step (0.05 s)
      input_cost: feedforward
      lyapunov: {auxiliary: dyn}
      solver: fast
    - name: nmpc-abs
      type: lyapunov_nmpc
      horizon_s: 1.0
      steps: 20
      Q: [2, 2, 2, 10]
      R: [0.1, 0.1, 0.1, 0.1]       # on mu_ref itself, as printed in eq. 35
      u_min: [-3.5, -3.5, -3, -11.5]
      u_max: [3.5, 3.5, 3, 11.5]
      du_max: [0.5, 0.5, 0.5, 2.0]
      input_cost: absolute
      lyapunov: {auxiliary: dyn}
      solver: fast

validate:
  dt: 0.01
  scenarios:
    - name: lissajous-table2
      duration_s: 30
      reference: {type: lissajous, x: [3, 0.4, 3], y: [3, 0.8, 0], z: [1.5, 0.2, 8], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin, dyn, kin-nodelay, dyn-nodelay, nmpc, nmpc-abs]
      # the paper's steady-state error bounds as the repository documents them
      # (benchmarks/paper_baselines.py); shown beside quadsyn's figures, never computed with
      published:
        source: "NMPC-vs-baseline paper (Drones 2023), steady-state bounds quoted in benchmarks/paper_baselines.py"
        upper_bounds:
          kin: {steady_max_abs_error.x: 0.6, steady_max_abs_error.y: 1.0}
          dyn: {steady_max_abs_error.x: 0.3, steady_max_abs_error.y: 0.5}
