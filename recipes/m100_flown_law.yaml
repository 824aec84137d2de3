# The law the M100 actually flew, recovered from its own closed-loop log (../shared/data, not
# shipped with quadsyn; the recipe runs only where that folder is present). The authors' flight
# code logged the kinematic command vc and the desired velocity hd_p beside the command sent
# vref; type flown_law fits eq. 25 and eq. 29-30 to them (quadsyn/identify/law_recovery.py) and
# refuses a law that does not reproduce the logged commands (p99 residual above 5 % of the
# logged p99 on an axis). On this flight it finds K1 = K2 = [1, 1, 1, 1], K3 = K4 = [1, 1, 1, 1],
# the C term on the commanded velocity, mu_c_dot by backward difference over 1/30 s and the
# flight computer's own diagonal model M, C; see the recovery without synthesizing with
#     python -m quadsyn.cli recover-law recipes/m100_flown_law.yaml
# The velocity model is identified from the open-loop flights (Test1-3, Test4 held out), and the
# flown law is validated beside the paper's gains along the same desired trajectory.
name: m100-flown-law

identify:
  logs: [../../shared/data/m100/Test1.mat, ../../shared/data/m100/Test2.mat,
         ../../shared/data/m100/Test3.mat]
  validation_logs: [../../shared/data/m100/Test4.mat]
  structure: diagonal
  delay: auto

synthesize:
  controllers:
    - name: flown
      type: flown_law
      log:
        path: ../../shared/data/m100/T_MinNorma_UAV_DinInv_Real_exp1.mat
        time: nominal                  # the flight code's 1/30 s grid (period_s: its median)
        variables: {t: t, x: "h[0]", y: "h[1]", z: "h[2]", psi: "h[3]",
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
  scenarios:
    - name: replay-exp1
      duration_s: 60
      reference:
        type: log
        path: ../../shared/data/m100/T_MinNorma_UAV_DinInv_Real_exp1.mat
        time: nominal
        variables: {t: t, x: "h[0]", y: "h[1]", z: "h[2]", psi: "h[3]",
                    u_l: "v[0]", u_m: "v[1]", u_n: "v[2]", omega: "v[3]",
                    u_l_ref: "vref[0]", u_m_ref: "vref[1]", u_n_ref: "vref[2]",
                    omega_ref: "vref[3]",
                    x_d: "hd[0]", y_d: "hd[1]", z_d: "hd[2]", psi_d: "hd[3]",
                    x_d_dot: "hd_p[0]", y_d_dot: "hd_p[1]", z_d_dot: "hd_p[2]",
                    psi_d_dot: "hd_p[3]"}
      initial: from_log
      compare: flown
      plant: model
      controllers: [flown, kin, dyn]
