name: c
model: ../_shared/model.yaml
synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
validate:
  dt: 0.01
  scenarios:
    - name: s0
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s1
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s2
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s3
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s4
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s5
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s6
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s7
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s8
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s9
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s10
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s11
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s12
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s13
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s14
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s15
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s16
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s17
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s18
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s19
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s20
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s21
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s22
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s23
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s24
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s25
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s26
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s27
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s28
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s29
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s30
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s31
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s32
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s33
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s34
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s35
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s36
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s37
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s38
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s39
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s40
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s41
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s42
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s43
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s44
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s45
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s46
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s47
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s48
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s49
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s50
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s51
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s52
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s53
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s54
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s55
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s56
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s57
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s58
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s59
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s60
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s61
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s62
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s63
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s64
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s65
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s66
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s67
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s68
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s69
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s70
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s71
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s72
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s73
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s74
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s75
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s76
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s77
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s78
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s79
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s80
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s81
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s82
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s83
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s84
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s85
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s86
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s87
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s88
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s89
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s90
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s91
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s92
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s93
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s94
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s95
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s96
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s97
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s98
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s99
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
    - name: s100
      duration_s: 2
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
