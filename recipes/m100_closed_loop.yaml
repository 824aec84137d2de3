# Example (not part of the quickstart): identify the DJI M100 from a real closed-loop tracking
# flight (kinematic controller with dynamic compensation) and validate on the open-loop Test4
# run, from ../shared/data (not shipped with quadsyn). The closed-loop log names its variables
# row by row; the open-loop Test4 keeps the M100 layout. The log carries the desired trajectory
# hd, so identify warns that it was flown under feedback (biased delay and gain estimates).
name: m100-closed-loop
identify:
  logs:
    - path: ../../shared/data/m100/T_MinNorma_UAV_DinInv_Real_exp1.mat
      variables: {dt: dt, x: "h[0]", y: "h[1]", z: "h[2]", psi: "h[3]",
                  u_l: "v[0]", u_m: "v[1]", u_n: "v[2]", omega: "v[3]",
                  u_l_ref: "vref[0]", u_m_ref: "vref[1]", u_n_ref: "vref[2]",
                  omega_ref: "vref[3]",
                  x_d: "hd[0]", y_d: "hd[1]", z_d: "hd[2]", psi_d: "hd[3]"}
  validation_logs: [../../shared/data/m100/Test4.mat]
  structure: diagonal
  delay: auto
  # estimator: instrumental   # the desired trajectory as instrument (quadsyn/identify/
  #   instrumental.py); psi_d is constant on this flight, so yaw has no instrument and keeps
  #   least squares (with a warning); measured delays and Test4 RMSE: see tests/identify/
  #   test_instrumental.py
