# Replay of a real closed-loop M100 flight (../shared/data, not shipped with quadsyn; the recipe
# runs only where that folder is present). The flight T_MinNorma_UAV_DinInv_Real_exp1.mat was
# flown by the authors' kinematic controller with dynamic compensation; `flown` recovers that
# law, its gains and the flight computer's own model from the logged commands (vc, vref) and
# flies it (type flown_law: synthesize refuses it when the recovery residual is above its
# threshold). `dyn` is the paper's printed law (C mu damping, delay prediction) beside it.
# quadsyn identifies the velocity model, its input disturbance and its sensing errors (position
# noise and drift against the integrated velocity) from the OPEN-LOOP flights only (Test1-Test3;
# Test4 held out; identify.disturbance: spectral), then flies both laws along the desired
# trajectory on its own nominal time base, from the flight's first pose and velocity, with the
# identified disturbance and sensing and the logged loop's timing jitter (9 % of the period),
# 100 seeded draws. compare: flown scores the logged flight's own errors over the same windows;
# the report shows where the real flight falls in the band of the logged (estimated) pose.
#     python -m quadsyn.cli run recipes/m100_replay.yaml
name: m100-replay

identify:
  logs: [../../shared/data/m100/Test1.mat, ../../shared/data/m100/Test2.mat,
         ../../shared/data/m100/Test3.mat]
  validation_logs: [../../shared/data/m100/Test4.mat]
  structure: diagonal
  delay: auto
  disturbance: spectral

synthesize:
  controllers:
    - name: flown
      type: flown_law
      log:
        path: ../../shared/data/m100/T_MinNorma_UAV_DinInv_Real_exp1.mat
        time: nominal
        variables: {dt: dt, t: t, x: "h[0]", y: "h[1]", z: "h[2]", psi: "h[3]",
                    u_l: "v[0]", u_m: "v[1]", u_n: "v[2]", omega: "v[3]",
                    u_l_ref: "vref[0]", u_m_ref: "vref[1]", u_n_ref: "vref[2]",
                    omega_ref: "vref[3]",
                    u_l_c: "vc[0]", u_m_c: "vc[1]", u_n_c: "vc[2]", omega_c: "vc[3]",
                    x_d: "hd[0]", y_d: "hd[1]", z_d: "hd[2]", psi_d: "hd[3]",
                    x_d_dot: "hd_p[0]", y_d_dot: "hd_p[1]", z_d_dot: "hd_p[2]",
                    psi_d_dot: "hd_p[3]"}
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: dyn, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1], K4: [1, 1, 1, 1]}

validate:
  dt: 0.01
  sweep: {runs: 100, seed: 0}
  scenarios:
    - name: replay-exp1
      duration_s: 60
      reference:
        type: log
        path: ../../shared/data/m100/T_MinNorma_UAV_DinInv_Real_exp1.mat
        time: nominal
        variables: {dt: dt, t: t, x: "h[0]", y: "h[1]", z: "h[2]", psi: "h[3]",
                    u_l: "v[0]", u_m: "v[1]", u_n: "v[2]", omega: "v[3]",
                    u_l_ref: "vref[0]", u_m_ref: "vref[1]", u_n_ref: "vref[2]",
                    omega_ref: "vref[3]",
                    x_d: "hd[0]", y_d: "hd[1]", z_d: "hd[2]", psi_d: "hd[3]"}
      initial: from_log
      compare: flown
      plant: {type: model, disturbance: identified, sensing: identified, period_jitter: 0.09}
      controllers: [flown, dyn]
