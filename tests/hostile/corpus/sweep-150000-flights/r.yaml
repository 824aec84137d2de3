name: c
model: ../_shared/model.yaml
synthesize:
  controllers:
    - {name: k0, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k1, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k2, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k3, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k4, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k5, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k6, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k7, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k8, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k9, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k10, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k11, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k12, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k13, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k14, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k15, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k16, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k17, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k18, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k19, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k20, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k21, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k22, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k23, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k24, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k25, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k26, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k27, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k28, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k29, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k30, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k31, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k32, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k33, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k34, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k35, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k36, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k37, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k38, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k39, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k40, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k41, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k42, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k43, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k44, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k45, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k46, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k47, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k48, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k49, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
validate:
  dt: 0.01
  sweep: {runs: 1000}
  scenarios:
    - name: s0
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [k0, k1, k2, k3, k4, k5, k6, k7, k8, k9, k10, k11, k12, k13, k14, k15, k16, k17, k18, k19, k20, k21, k22, k23, k24, k25, k26, k27, k28, k29, k30, k31, k32, k33, k34, k35, k36, k37, k38, k39, k40, k41, k42, k43, k44, k45, k46, k47, k48, k49]
    - name: s1
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [k0, k1, k2, k3, k4, k5, k6, k7, k8, k9, k10, k11, k12, k13, k14, k15, k16, k17, k18, k19, k20, k21, k22, k23, k24, k25, k26, k27, k28, k29, k30, k31, k32, k33, k34, k35, k36, k37, k38, k39, k40, k41, k42, k43, k44, k45, k46, k47, k48, k49]
    - name: s2
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [k0, k1, k2, k3, k4, k5, k6, k7, k8, k9, k10, k11, k12, k13, k14, k15, k16, k17, k18, k19, k20, k21, k22, k23, k24, k25, k26, k27, k28, k29, k30, k31, k32, k33, k34, k35, k36, k37, k38, k39, k40, k41, k42, k43, k44, k45, k46, k47, k48, k49]
