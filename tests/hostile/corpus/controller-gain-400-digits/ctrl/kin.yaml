name: kin
type: kinematic
level: velocity
period_s: 0.03333333333333333
delay_compensation: predict
K1:
- 9999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999
- 1
- 1
- 1
K2:
- 2.0
- 2.0
- 2.0
- 10.0
model:
  kind: velocity
  structure: diagonal
  params:
    p1: 0.155
    p2: 0.0
    p3: 0.169
    p4: 0.0
    p5: 0.319
    p6: 0.0
    p7: 0.0
    p8: 0.165
    p9: 0.97
    p10: 0.0
    p11: 0.955
    p12: 0.0
    p13: 0.971
    p14: 0.0
    p15: 0.0
    p16: 0.0
    p17: 0.0
    p18: 1.0
  delay_s:
    u_l: 0.25
    u_m: 0.22
    u_n: 0.08
    omega: 0.05
  point_of_interest:
    dx: 0.0
    dy: 0.0
certificate:
  passed: true
  checks:
    K1_positive_definite:
      passed: true
      margin: 1.0
    K2_positive_definite:
      passed: true
      margin: 2.0
  guarantee: 'With perfect velocity tracking (mu = mu_c) and no delay, V = 1/2 e''e
    decreases: V_dot = -e'' K2 tanh(K2^-1 K1 e) < 0 for e != 0 when K1, K2 are positive
    diagonal (eq. 26-27); tanh bounds the command by |eta_d_dot| + K2.'
model_source:
  path: ../model.yaml
  sha256: 315242d10017fce581e3c29e8e24feef1de56edb454f15319034084f9033abac
recipe_entry:
  sha256: f16db262637b54f2dffdb624e006ca5f669fc2b81d8ad372c990e1936aa1db19
format: 1
content_sha256: 84c0ec4cf98d323711def30f1f22b8cd718c428edb75072c71118ea1bba39ec5
