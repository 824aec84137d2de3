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
    - {name: k50, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k51, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k52, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k53, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k54, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k55, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k56, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k57, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k58, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k59, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k60, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k61, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k62, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k63, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k64, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k65, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k66, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k67, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k68, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k69, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k70, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k71, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k72, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k73, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k74, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k75, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k76, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k77, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k78, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k79, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k80, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k81, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k82, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k83, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k84, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k85, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k86, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k87, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k88, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k89, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k90, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k91, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k92, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k93, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k94, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k95, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k96, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k97, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k98, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k99, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: k100, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
validate:
  dt: 0.01
  scenarios:
    - name: s
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [k0]
