# The real-world scenario of the NMPC-vs-baseline paper (Drones 2023), Table 7: x = 3 sin 0.16t + 3,
# y = 3 sin 0.32t, z = 1.5 sin 0.2t + 8, psi = 0 from eta0 = (2, 0, 1, 0), flown on the
# high-fidelity plant: the M100-class rigid body behind its inner velocity loop, in a 6 m/s wind
# with Dryden gusts, noisy pose and velocity measurements through a Kalman filter, and 10 % loop
# jitter. The controllers are synthesized on the model identified from the quickstart log, so the
# plant disagrees with their design model. 20 seeded draws per controller:
#     python -m quadsyn.cli run recipes/paper_table7_wind.yaml
name: paper-table7-wind

identify:
  logs: [../data/quickstart_flight.csv]
  holdout: 0.25

synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: dyn, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1], K4: [1, 1, 1, 1]}
    - name: nmpc
      type: lyapunov_nmpc
      horizon_s: 1.0
      steps: 20
      Q: [2, 2, 2, 10]
      R: [0.1, 0.1, 0.1, 0.1]
      u_min: [-3.5, -3.5, -3, -11.5]
      u_max: [3.5, 3.5, 3, 11.5]
      du_max: [0.5, 0.5, 0.5, 2.0]
      lyapunov: {auxiliary: dyn}
      solver: fast

validate:
  dt: 0.01
  sweep: {runs: 20, seed: 1}
  scenarios:
    - name: table7-wind
      duration_s: 60
      reference: {type: lissajous, x: [3, 0.16, 3], y: [3, 0.32, 0], z: [1.5, 0.2, 8], psi: 0}
      initial: {eta: [2, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant:
        type: rigid_body
        interface: velocity
        airframe: m100
        wind: {mean_mps: [6], direction_deg: 30, turbulence: dryden, height_m: 8}
        sensors: {position_std_m: 0.05, yaw_std_rad: 0.01, velocity_std_mps: 0.05,
                  estimator: kalman}
        period_jitter: 0.1
      controllers: [kin, dyn, nmpc]
