# Replay of a real closed-loop M100 flight (../shared/data, not shipped with quadsyn; the recipe
# runs only where that folder is present): the authors' kinematic controller with dynamic
# compensation flew the desired trajectory hd of T_MinNorma_UAV_DinInv_Real_exp1.mat. quadsyn
# identifies the velocity model and its input disturbance from the OPEN-LOOP identification
# flights only (Test1-Test3; Test4 held out), synthesizes the same two laws with the paper's
# gains, and flies them along the same desired trajectory from the flight's first pose and
# velocity, with the identified disturbance and the logged loop's timing jitter (9 % of the
# period), 20 seeded draws. compare: flown scores the logged flight's own errors over the same
# windows, so the report shows where the real flight falls in the predicted distribution.
#     python -m quadsyn.cli run recipes/m100_replay.yaml
name: m100-replay

identify:
  logs: [../../shared/data/m100/Test1.mat, ../../shared/data/m100/Test2.mat,
         ../../shared/data/m100/Test3.mat]
  validation_logs: [../../shared/data/m100/Test4.mat]
  structure: diagonal
  delay: auto
  disturbance: gauss_markov

synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: dyn, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1], K4: [1, 1, 1, 1]}

validate:
  dt: 0.01
  sweep: {runs: 20, seed: 0}
  scenarios:
    - name: replay-exp1
      duration_s: 60
      reference:
        type: log
        path: ../../shared/data/m100/T_MinNorma_UAV_DinInv_Real_exp1.mat
        variables: {dt: dt, x: "h[0]", y: "h[1]", z: "h[2]", psi: "h[3]",
                    u_l: "v[0]", u_m: "v[1]", u_n: "v[2]", omega: "v[3]",
                    u_l_ref: "vref[0]", u_m_ref: "vref[1]", u_n_ref: "vref[2]",
                    omega_ref: "vref[3]",
                    x_d: "hd[0]", y_d: "hd[1]", z_d: "hd[2]", psi_d: "hd[3]"}
      initial: from_log
      compare: flown
      plant: {type: model, disturbance: identified, period_jitter: 0.09}
      controllers: [kin, dyn]
