delay_s:
  omega: 0.05
  u_l: 0.25
  u_m: 0.22
  u_n: 0.08
equations:
  axes:
    omega:
      input: omega_ref
      params:
        C: p18
        M: p8
      transfer_function:
        delay_s: 0.05
        den:
        - 0.165
        - 1.0
        num:
        - 1.0
    u_l:
      input: u_l_ref
      params:
        C: p9
        M: p1
      transfer_function:
        delay_s: 0.25
        den:
        - 0.155
        - 0.97
        num:
        - 1.0
    u_m:
      input: u_m_ref
      params:
        C: p11
        M: p3
      transfer_function:
        delay_s: 0.22
        den:
        - 0.169
        - 0.955
        num:
        - 1.0
    u_n:
      input: u_n_ref
      params:
        C: p13
        M: p5
      transfer_function:
        delay_s: 0.08
        den:
        - 0.319
        - 0.971
        num:
        - 1.0
  coupling:
  - coefficient: 0.0
    column: omega
    matrix: M
    offset: dx
    omega_power: 1
    param: p2
    row: u_l
  - coefficient: 0.0
    column: omega
    matrix: M
    offset: dy
    omega_power: 1
    param: p4
    row: u_m
  - coefficient: 0.0
    column: u_l
    matrix: M
    offset: dx
    omega_power: 1
    param: p6
    row: omega
  - coefficient: 0.0
    column: u_m
    matrix: M
    offset: dy
    omega_power: 1
    param: p7
    row: omega
  - coefficient: 0.0
    column: omega
    matrix: C
    offset: dx
    omega_power: 1
    param: p10
    row: u_l
  - coefficient: 0.0
    column: omega
    matrix: C
    offset: dy
    omega_power: 1
    param: p12
    row: u_m
  - coefficient: 0.0
    column: u_l
    matrix: C
    offset: dy
    omega_power: 2
    param: p14
    row: omega
  - coefficient: 0.0
    column: u_m
    matrix: C
    offset: dx
    omega_power: 2
    param: p15
    row: omega
  - coefficient: 0.0
    column: omega
    matrix: C
    offset: dx^2
    omega_power: 2
    param: p16
    row: omega
  - coefficient: 0.0
    column: omega
    matrix: C
    offset: dy^2
    omega_power: 2
    param: p17
    row: omega
  coupling_note: each term adds coefficient * omega^omega_power to M[row, column]
    or C[row, column]; all vanish at omega = 0 (hover)
  form: M(omega) mu_dot + C(omega) mu = mu_ref(t - tau);  eta_dot = J(psi) mu
  input:
  - u_l_ref
  - u_m_ref
  - u_n_ref
  - omega_ref
  kinematics: J(psi) = [[cos psi, -sin psi, 0, -(dx sin psi + dy cos psi)], [sin psi,
    cos psi, 0, dx cos psi - dy sin psi], [0, 0, 1, 0], [0, 0, 0, 1]]
  point_of_interest:
    dx: 0.0
    dy: 0.0
  state:
  - u_l
  - u_m
  - u_n
  - omega
  transfer_function: mu_i(s) / mu_ref_i(s) = e^{-delay_s s} num(s) / den(s), coefficients
    highest power of s first
format: 2
kind: velocity
params:
  p1: 0.155
  p10: 0.0
  p11: 0.955
  p12: 0.0
  p13: 0.971
  p14: 0.0
  p15: 0.0
  p16: 0.0
  p17: 0.0
  p18: 1.0
  p2: 0.0
  p3: 0.169
  p4: 0.0
  p5: 0.319
  p6: 0.0
  p7: 0.0
  p8: 0.165
  p9: 0.5
point_of_interest:
  dx: 0.0
  dy: 0.0
structure: diagonal
