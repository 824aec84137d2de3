name: c
model: ../_shared/model.yaml
synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
validate:
  dt: 0.01
  scenarios:
    - name: s
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
