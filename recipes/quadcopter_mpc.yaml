# Motor-level quadcopter MPC after the EPFL ME-425 mini-project "Designing an MPC for a quadcopter":
# four decoupled linear MPCs (x, y, z, yaw) with LQR terminal cost and maximal invariant terminal
# sets, offset-free z control against a thrust bias, and a full-state NMPC, all flying the
# nonlinear 12-state rigid-body plant. Airframe "me425" is the course's quadcopter (Quad.m);
# "crazyflie2" (Foerster 2015) is shipped too. Angles in radians unless a key says _deg.
name: quadcopter-mpc

synthesize:
  controllers:
    - name: lmpc
      type: linear_mpc
      airframe: me425
      Ts: 0.2
      N: 20
      Q: {x: [1, 20, 2, 5], y: [1, 20, 2, 5], z: [2, 10], yaw: [1, 10]}
      R: {x: 1, y: 1, z: 1, yaw: 1}          # on the input normalized by its bound
      angle_limit_deg: 2                     # |alpha|, |beta| <= 2 deg
      angle_tightening_deg: 0.2              # the MPC enforces 1.8 deg: margin for the nonlinearity
      input_share: {F: 0.5, M_alpha: 0.3, M_beta: 0.3, M_gamma: 0.2}
      heading_frame: true
      solver: daqp
    - name: ofmpc
      type: offset_free_mpc
      airframe: me425
      Ts: 0.2
      N: 20
      observer: {type: pole_placement, poles: [0.5, 0.6, 0.7]}
    - name: ofmpc-kf
      type: offset_free_mpc
      airframe: me425
      observer: {type: kalman, process_noise: [1.0e-4, 1.0e-4], disturbance_noise: 0.1,
                 measurement_noise: [1.0e-4, 1.0e-4]}
    - name: nmpc
      type: full_state_nmpc
      airframe: me425
      Ts: 0.2
      N: 20
      substeps: 2
      angle_limit_deg: 30
      solver: ipopt

validate:
  dt: 0.01
  scenarios:
    - name: regulate-2m-45deg
      duration_s: 10
      plant: rigid_body
      initial: {position: [2, 2, 2], yaw_deg: 45}
      reference: {type: setpoint, position: [0, 0, 0], yaw: 0}
      controllers: [lmpc, nmpc]
    - name: track-minus-2m-45deg
      duration_s: 10
      plant: rigid_body
      initial: {position: [0, 0, 0], yaw: 0}
      reference: {type: setpoint, position: [-2, -2, -2], yaw: 0.7853981633974483}
      controllers: [lmpc, nmpc]
    - name: offset-free-z-bias
      duration_s: 10
      plant: {type: rigid_body, airframe: me425, input_bias: [-0.1, -0.1, -0.1, -0.1]}
      initial: {position: [0, 0, 1], yaw: 0}
      reference: {type: setpoint, position: [0, 0, 1], yaw: 0}
      controllers: [lmpc, ofmpc, ofmpc-kf]   # lmpc: no observer, keeps a steady offset
    - name: path-of-set-points
      duration_s: 30
      plant: rigid_body
      initial: {position: [0, 0, 0], yaw: 0}
      reference: {type: steps, times: [0, 10, 20],
                  positions: [[2, 0, 1], [2, 2, 1], [0, 2, 0]], yaws: [0, 0.7853981633974483, 0]}
      controllers: [lmpc, nmpc]
