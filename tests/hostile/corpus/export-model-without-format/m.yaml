delay_s:
  omega: 0.05
  u_l: 0.25
  u_m: 0.22
  u_n: 0.08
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
  p9: 0.97
point_of_interest:
  dx: 0.0
  dy: 0.0
structure: diagonal
