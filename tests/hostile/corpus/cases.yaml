# The hostile-input corpus (issue 14), written by tests/hostile/make_corpus.py and
# replayed by tests/hostile/test_corpus.py. Each case runs `quadsyn <command>` in
# its folder; exit is the expected code, stderr a regex the one stderr line must
# match (null: no check); setup lists what the test makes before running.
- id: recipe-latin1
  family: recipe
  class: text decoding
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*UTF-8
- id: recipe-utf16
  family: recipe
  class: text decoding
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*UTF-8
- id: recipe-binary
  family: recipe
  class: text decoding
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: r\.yaml
- id: recipe-alias-bomb-run
  family: recipe
  class: YAML construction
  command:
  - run
  - r.yaml
  exit: 2
  stderr: r\.yaml.*alias
- id: recipe-alias-bomb-synthesize
  family: recipe
  class: YAML construction
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: r\.yaml.*alias
- id: recipe-alias-bomb-check
  family: recipe
  class: YAML construction
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*alias
- id: recipe-alias-bomb-in-name
  family: recipe
  class: YAML construction
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*alias
- id: recipe-deep-lists
  family: recipe
  class: YAML construction
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*(nest|deep)
- id: recipe-deep-mappings
  family: recipe
  class: YAML construction
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: r\.yaml.*(nest|deep)
- id: recipe-duplicate-key
  family: recipe
  class: YAML construction
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*duplicate key 'name'
- id: recipe-duplicate-nested-key
  family: recipe
  class: YAML construction
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: duplicate key 'K1'
- id: recipe-python-tag
  family: recipe
  class: YAML construction
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml
- id: recipe-huge-file
  family: recipe
  class: YAML construction
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*(MB|bytes|large)
  setup:
    pad:
      r.yaml: 5242880
  note: the 5 MB variant is made at test time (setup pad)
- id: recipe-not-a-mapping
  family: recipe
  class: field types
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*mapping
- id: recipe-empty
  family: recipe
  class: field types
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml
- id: name-list
  family: recipe
  class: field types
  command:
  - check
  - r.yaml
  exit: 2
  stderr: name
- id: controller-name-list
  family: recipe
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.name
- id: controller-name-mapping
  family: recipe
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.name
- id: scenario-controller-list
  family: recipe
  class: field types
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: scenarios\[0\]\.controllers
- id: scenario-controller-mapping
  family: recipe
  class: field types
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: scenarios\[0\]\.controllers
- id: scenario-implementation-unknown
  family: recipe
  class: field types
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: scenarios\[0\]\.implementation
- id: scenario-implementation-list
  family: recipe
  class: field types
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: scenarios\[0\]\.implementation
- id: dyn-kinematic-list
  family: recipe
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[1\]\.kinematic
- id: name-nul
  family: recipe
  class: field types
  command:
  - check
  - r.yaml
  exit: 2
  stderr: name
- id: controller-name-nul
  family: recipe
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.name
- id: name-too-long
  family: recipe
  class: field types
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: name
- id: log-path-too-long
  family: recipe
  class: field types
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.logs\[0\]
- id: log-path-nul
  family: recipe
  class: field types
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.logs\[0\]
- id: model-path-too-long
  family: recipe
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: model
- id: long-value-quoted
  family: recipe
  class: field types
  command:
  - check
  - r.yaml
  exit: 2
  stderr: identify\.structure
- id: name-dotdot
  family: recipe
  class: names and paths
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: name should be a name
- id: name-slash
  family: recipe
  class: names and paths
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: name should be a name
- id: controller-name-dotdot
  family: recipe
  class: names and paths
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.name
- id: scenario-name-dotdot
  family: recipe
  class: names and paths
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: scenarios\[0\]\.name should be a name
- id: name-only
  family: recipe
  class: names and paths
  command:
  - run
  - r.yaml
  exit: 2
  stderr: no simulate_log, identify, synthesize or validate section
- id: nmpc-ipopt-name
  family: recipe
  class: names and paths
  command:
  - run
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: null
- id: nmpc-fast-name
  family: recipe
  class: names and paths
  command:
  - run
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: null
- id: holdout-1e-9
  family: recipe
  class: numeric ranges
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.holdout
- id: holdout-1
  family: recipe
  class: numeric ranges
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.holdout
- id: filter-lambda-1e9
  family: recipe
  class: numeric ranges
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.filter_lambda
- id: delay-1e9
  family: recipe
  class: numeric ranges
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.delay
- id: delay-negative
  family: recipe
  class: numeric ranges
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.delay
- id: delay-max-1e9
  family: recipe
  class: numeric ranges
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.delay_max_s
- id: filter-lambda-nan
  family: recipe
  class: numeric ranges
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: identify\.filter_lambda
- id: validate-dt-1e-9
  family: recipe
  class: numeric ranges
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: validate\.dt
- id: validate-dt-0
  family: recipe
  class: numeric ranges
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: validate\.dt
- id: period-1e-9
  family: recipe
  class: numeric ranges
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.period_s
- id: duration-3600-dt-1e-5
  family: recipe
  class: numeric ranges
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: duration_s|steps
- id: duration-1e9
  family: recipe
  class: numeric ranges
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: duration_s
- id: amplitude-1e308
  family: recipe
  class: numeric ranges
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: reference
- id: steady-after-nan
  family: recipe
  class: numeric ranges
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: steady_after_s should be finite
- id: initial-1e300
  family: recipe
  class: numeric ranges
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: initial
- id: nmpc-horizon-1e9
  family: recipe
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.horizon_s
- id: nmpc-steps-100000
  family: recipe
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.steps
- id: nmpc-period-1e-9
  family: recipe
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.period_s
- id: lmpc-ts-1e9
  family: recipe
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.Ts
- id: lmpc-ts-1e-6
  family: recipe
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.Ts
- id: lmpc-n-1e6
  family: recipe
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: controllers\[0\]\.N\b
- id: csv-valid
  family: csv
  class: control (accepted)
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: null
- id: csv-empty
  family: csv
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: log\.csv.*(empty|readable|no columns)
- id: csv-header-only
  family: csv
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: log\.csv
- id: csv-missing-column
  family: csv
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: missing column 'z'
- id: csv-non-numeric
  family: csv
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: column 't'.*non-numeric
- id: csv-latin1
  family: csv
  class: text decoding
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: log\.csv
- id: csv-1e300-column
  family: csv
  class: numeric ranges
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: log\.csv
- id: csv-inf-column
  family: csv
  class: numeric ranges
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: log\.csv.*(NaN|inf)
- id: csv-time-ms
  family: csv
  class: time units
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: milliseconds
- id: csv-time-us
  family: csv
  class: time units
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: microseconds
- id: csv-time-index
  family: csv
  class: time units
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: sample index
- id: csv-time-ns
  family: csv
  class: time units
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: median sample period
- id: csv-yaw-degrees
  family: csv
  class: plausibility
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: degrees
- id: csv-velocity-swapped
  family: csv
  class: plausibility
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: derivative of the logged position
- id: csv-decreasing-time
  family: csv
  class: plausibility
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: not increasing
- id: csv-duplicated-timestamps
  family: csv
  class: plausibility
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: duplicated timestamp
- id: csv-time-nominal
  family: csv
  class: field types
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: identify\.logs\[0\]\.time is nominal, but a csv log
- id: csv-too-short
  family: csv
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: too short
- id: refcsv-empty
  family: csv
  class: reference CSV
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: reference\.path
- id: refcsv-non-numeric
  family: csv
  class: reference CSV
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: reference\.path.*numbers
- id: refcsv-latin1
  family: csv
  class: reference CSV
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: reference\.path
- id: mat-valid
  family: mat
  class: control (accepted)
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: null
- id: mat-string-h
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: '''h''.*text'
- id: mat-cell-h
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: '''h''.*cell'
- id: mat-struct-h
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: '''h''.*struct'
- id: mat-sparse-h
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: '''h''.*sparse'
- id: mat-sparse-dt
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: '''dt''.*sparse'
- id: mat-complex-h
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: '''h''.*complex'
- id: mat-complex-dt
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: '''dt''.*complex'
- id: mat-empty-h
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: '''h''.*empty'
- id: mat-missing-variable
  family: mat
  class: missing fields
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: hp
- id: mat-dt-ms
  family: mat
  class: time units
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: milliseconds
- id: mat-t-index-nominal
  family: mat
  class: time units
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: sample index
- id: mat-short-variable
  family: mat
  class: missing fields
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: log\.mat
- id: mat-not-a-mat
  family: mat
  class: text decoding
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: log\.mat
- id: mat-truncated
  family: mat
  class: log encodings
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: log\.mat
- id: ulog-valid
  family: ulog
  class: control (accepted)
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: null
- id: ulog-missing-position
  family: ulog
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: vehicle_local_position.*\bx\b
- id: ulog-missing-velocity
  family: ulog
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: vehicle_local_position.*vx
- id: ulog-missing-q3
  family: ulog
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: vehicle_attitude.*q\[3\]
- id: ulog-setpoint-without-velocity
  family: ulog
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: vx, vy, vz
- id: ulog-no-setpoints
  family: ulog
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: no velocity setpoints
- id: ulog-duplicated-timestamps
  family: ulog
  class: plausibility
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: duplicated timestamp
- id: ulog-too-short
  family: ulog
  class: missing fields
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: too short
- id: ulog-garbage
  family: ulog
  class: log encodings
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: log\.ulg
- id: inspect-ulog-garbage
  family: ulog
  class: log encodings
  command:
  - inspect
  - log.ulg
  - --json
  exit: 2
  stderr: 'log\.ulg: not a readable ULog file'
- id: inspect-format-unknown
  family: file kinds
  class: names and paths
  command:
  - inspect
  - log.ulg
  - --format
  - xls
  exit: 2
  stderr: --format should be one of auto, csv, mat, ulog, rosbag but is 'xls'
- id: mat73-valid
  family: mat
  class: control (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: inspect-mat73-truncated
  family: mat
  class: log encodings
  command:
  - inspect
  - log.mat
  exit: 2
  stderr: 'log\.mat: not a readable MATLAB file'
- id: check-ulog-remapped-topic-missing
  family: ulog
  class: missing fields
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'log\.ulg: identify\.logs\[0\]: identify would refuse this log: commands: missing topic my_setpoint'
- id: recipe-ulog-field-not-a-name
  family: recipe
  class: field types
  command:
  - check
  - r.yaml
  exit: 2
  stderr: identify\.fields\.trajectory_setpoint\.vx should be the log's field name but is 3
- id: model-latin1
  family: model yaml
  class: text decoding
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*UTF-8
- id: model-missing-params
  family: model yaml
  class: missing fields
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*params
- id: model-missing-p5
  family: model yaml
  class: missing fields
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*p5
- id: model-missing-delay
  family: model yaml
  class: missing fields
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: delay_s should map'
- id: model-negative-delay
  family: model yaml
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*delay_s
- id: model-delay-1e9
  family: model yaml
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*delay_s
- id: model-param-string
  family: model yaml
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*p1
- id: model-param-nan
  family: model yaml
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*p1
- id: model-param-list
  family: model yaml
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*p9
- id: model-kind-wrong
  family: model yaml
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*kind
- id: model-not-mapping
  family: model yaml
  class: field types
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*mapping
- id: model-alias-bomb
  family: model yaml
  class: YAML construction
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: m\.yaml.*alias
- id: model-negative-inertia-u_l
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p1 should be positive \(an inertia term'
- id: model-negative-drag-u_l
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p9 should be non-negative \(a drag term'
- id: model-negative-inertia-u_m
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p3 should be positive \(an inertia term'
- id: model-negative-drag-u_m
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p11 should be non-negative \(a drag term'
- id: model-negative-inertia-u_n
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p5 should be positive \(an inertia term'
- id: model-negative-drag-u_n
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p13 should be non-negative \(a drag term'
- id: model-negative-inertia-omega
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p8 should be positive \(an inertia term'
- id: model-negative-drag-omega
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p18 should be non-negative \(a drag term'
- id: model-zero-inertia
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: the inertia matrix M of eq\. 20 is singular: params\.p5 is 0'
- id: model-p9-1e308
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p9 should be at most 10000 in magnitude'
- id: model-p1-100000
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p1 should be at most 10000 in magnitude'
- id: model-p2--1e12
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p2 should be at most 10000 in magnitude'
- id: model-p14-30000
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p14 should be at most 10000 in magnitude'
- id: model-param-400-digits
  family: model yaml
  class: numeric ranges
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: params\.p9 should be a finite number but is an integer of about 400 digits'
- id: model-stderr-negative
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: stderr\.p1 should be non-negative'
- id: model-stderr-delay-negative
  family: model yaml
  class: physical bounds
  command:
  - synthesize
  - r.yaml
  exit: 2
  stderr: 'm\.yaml: stderr_delay_s\.u_m should be non-negative'
- id: export-model-format-unknown
  family: model yaml
  class: field types
  command:
  - export
  - m.yaml
  - --format
  - simulink
  - --out
  - o
  exit: 2
  stderr: --format should be one of python-control, matlab, json but is 'simulink'
- id: export-model-without-format
  family: model yaml
  class: missing fields
  command:
  - export
  - m.yaml
  - --out
  - o
  exit: 2
  stderr: 'm\.yaml: is a model file: --format python-control, matlab or json'
- id: export-model-dev-null
  family: model yaml
  class: file kinds
  command:
  - export
  - /dev/null
  - --format
  - json
  - --out
  - o
  exit: 2
  stderr: '/dev/null: is not a regular file \(expected a model\.yaml\)'
- id: export-model-equations-disagree
  family: model yaml
  class: plausibility
  command:
  - export
  - m.yaml
  - --format
  - matlab
  - --out
  - o
  exit: 2
  stderr: 'm\.yaml: equations\.axes\.u_l\.transfer_function\.den\[1\] is 0\.97 but params, delay_s and
    point_of_interest give 0\.5'
- id: model-is-dev-null
  family: model yaml
  class: file kinds
  command:
  - synthesize
  - r.yaml
  - --model
  - /dev/null
  exit: 2
  stderr: /dev/null.*regular file
- id: model-is-directory
  family: model yaml
  class: file kinds
  command:
  - synthesize
  - r.yaml
  - --model
  - .
  exit: 2
  stderr: '\.: is a folder'
- id: model-is-fifo
  family: model yaml
  class: file kinds
  command:
  - synthesize
  - r.yaml
  - --model
  - m.fifo
  exit: 2
  stderr: m\.fifo.*regular file
  setup:
    fifo: m.fifo
- id: controller-latin1
  family: controller yaml
  class: text decoding
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*UTF-8
- id: controller-missing-K1
  family: controller yaml
  class: missing fields
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*K1
- id: controller-missing-model
  family: controller yaml
  class: missing fields
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*model
- id: controller-missing-period
  family: controller yaml
  class: missing fields
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*period_s
- id: controller-negative-delay
  family: controller yaml
  class: numeric ranges
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*delay_s
- id: controller-K1-string
  family: controller yaml
  class: field types
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*(K1|big)
- id: controller-K2-short
  family: controller yaml
  class: field types
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*(K2|shape)
- id: controller-period-1e-9
  family: controller yaml
  class: numeric ranges
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*period_s
- id: controller-type-changed
  family: controller yaml
  class: field types
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*'banana'
- id: controller-name-changed
  family: controller yaml
  class: names and paths
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: name should be a name .* but is ''\.\./x'''
- id: controller-duplicate-key
  family: controller yaml
  class: YAML construction
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml.*duplicate key 'K1'
- id: controller-empty
  family: controller yaml
  class: missing fields
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml
- id: export-period-1e-9
  family: controller yaml
  class: numeric ranges
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: period_s should be at least 0\.001'
- id: export-missing-K1
  family: controller yaml
  class: missing fields
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: missing required key ''K1'''
- id: export-negative-delay
  family: controller yaml
  class: numeric ranges
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: kin\.yaml.*delay_s\.u_l
- id: controller-negative-inertia
  family: controller yaml
  class: physical bounds
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: model: params\.p1 should be positive'
- id: export-negative-inertia
  family: controller yaml
  class: physical bounds
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: model: params\.p1 should be positive'
- id: controller-negative-drag
  family: controller yaml
  class: physical bounds
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: model: params\.p13 should be non-negative'
- id: export-negative-drag
  family: controller yaml
  class: physical bounds
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: model: params\.p13 should be non-negative'
- id: controller-p9-1e308
  family: controller yaml
  class: physical bounds
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: model: params\.p9 should be at most 10000'
- id: export-p9-1e308
  family: controller yaml
  class: physical bounds
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: model: params\.p9 should be at most 10000'
- id: controller-model-file-edited
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: was synthesized on a model file of another content than .*model\.yaml'
- id: export-model-file-edited
  family: controller yaml
  class: tampered artifacts
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: was synthesized on a model file of another content than .*model\.yaml'
- id: controller-sha-edited
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: was synthesized on a model file of another content'
- id: export-sha-edited
  family: controller yaml
  class: tampered artifacts
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: was synthesized on a model file of another content'
- id: controller-embedded-model-edited
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: model is not the model of .*model\.yaml it names'
- id: export-embedded-model-edited
  family: controller yaml
  class: tampered artifacts
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: model is not the model of .*model\.yaml it names'
- id: controller-source-etc-passwd
  family: controller yaml
  class: names and paths
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: model_source\.path should name the model \.yaml'
- id: export-source-etc-passwd
  family: controller yaml
  class: names and paths
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: model_source\.path should name the model \.yaml'
- id: controller-source-dotdot-hosts
  family: controller yaml
  class: names and paths
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: model_source\.path should name the model \.yaml'
- id: export-source-dotdot-hosts
  family: controller yaml
  class: names and paths
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: model_source\.path should name the model \.yaml'
- id: controller-source-sha-short
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: model_source\.sha256 should be a sha256'
- id: export-source-sha-short
  family: controller yaml
  class: tampered artifacts
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: model_source\.sha256 should be a sha256'
- id: controller-certificate-flipped
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: certificate\.passed is false but its checks give true'
- id: export-certificate-flipped
  family: controller yaml
  class: tampered artifacts
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: certificate\.passed is false but its checks give true'
- id: controller-check-negative-margin
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: certificate\.checks\.K1_positive_definite\.passed is true but its margin'
- id: export-check-negative-margin
  family: controller yaml
  class: tampered artifacts
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: certificate\.checks\.K1_positive_definite\.passed is true but its margin'
- id: controller-gain-edited-margin-kept
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: certificate\.checks\.K2_positive_definite\.margin is 2\.0 but'
- id: export-gain-edited-margin-kept
  family: controller yaml
  class: tampered artifacts
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: certificate\.checks\.K2_positive_definite\.margin is 2\.0 but'
- id: controller-check-removed
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: certificate\.checks\.K1_positive_definite is missing'
- id: export-check-removed
  family: controller yaml
  class: tampered artifacts
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: certificate\.checks\.K1_positive_definite is missing'
- id: controller-gain-400-digits
  family: controller yaml
  class: numeric ranges
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: K1\[0\] should be a finite number but is an integer of about 400'
- id: export-gain-400-digits
  family: controller yaml
  class: numeric ranges
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: K1\[0\] should be a finite number but is an integer of about 400'
- id: controller-gain-negative
  family: controller yaml
  class: numeric ranges
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'kin\.yaml: K1 should be positive'
- id: export-gain-negative
  family: controller yaml
  class: numeric ranges
  command:
  - export
  - ctrl/kin.yaml
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: K1 should be positive'
- id: controller-from-another-recipe
  family: controller yaml
  class: stale results
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'ctrl/kin\.yaml: was synthesized from a different entry than r\.yaml synthesize\.controllers\[0\]'
- id: controller-recipe-entry-removed
  family: controller yaml
  class: stale results
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'ctrl/kin\.yaml: its content is not what it was synthesized with'
- id: controller-recipe-entry-removed-resealed
  family: controller yaml
  class: stale results
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'ctrl/kin\.yaml: has no recipe_entry'
- id: controller-seal-removed
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'ctrl/kin\.yaml: has no content_sha256 \(the seal synthesize writes'
- id: controller-gain-and-margin-edited
  family: controller yaml
  class: tampered artifacts
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: 'ctrl/kin\.yaml: its content is not what it was synthesized with \(content_sha256 [0-9a-f]{12}\.\.\.,
    the content''s [0-9a-f]{12}\.\.\.\)'
- id: controller-missing-file
  family: controller yaml
  class: missing fields
  command:
  - validate
  - r.yaml
  - --controllers
  - ctrl
  exit: 2
  stderr: kin\.yaml
- id: log-is-directory
  family: file kinds
  class: file kinds
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: 'logdir\.csv: is a folder, not a log file'
- id: log-is-dev-null
  family: file kinds
  class: file kinds
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: /dev/null.*regular file
- id: log-is-fifo
  family: file kinds
  class: file kinds
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: log\.csv.*regular file
  setup:
    fifo: log.csv
- id: log-option-fifo
  family: file kinds
  class: file kinds
  command:
  - identify
  - r.yaml
  - --log
  - x.csv
  exit: 2
  stderr: x\.csv.*regular file
  setup:
    fifo: x.csv
- id: recipe-is-fifo
  family: file kinds
  class: file kinds
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*regular file
  setup:
    fifo: r.yaml
- id: recipe-is-directory
  family: file kinds
  class: file kinds
  command:
  - run
  - r.yaml
  exit: 2
  stderr: r\.yaml.*(regular file|folder|directory)
- id: recipe-is-dev-null
  family: file kinds
  class: file kinds
  command:
  - synthesize
  - /dev/null
  exit: 2
  stderr: /dev/null.*regular file
- id: recipe-missing
  family: file kinds
  class: file kinds
  command:
  - validate
  - nothere.yaml
  exit: 2
  stderr: nothere\.yaml
- id: refcsv-is-fifo
  family: file kinds
  class: file kinds
  command:
  - validate
  - r.yaml
  exit: 2
  stderr: ref\.csv.*regular file
  setup:
    fifo: ref.csv
- id: yaml11-sexagesimal-1-30-duration
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 1:30 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-1-30-gain
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 1:30 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-1-30-dt
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 1:30 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-neg-duration
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: \-1:30 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-neg-gain
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: \-1:30 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-neg-dt
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: \-1:30 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-hms-duration
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 1:00:00 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-hms-gain
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 1:00:00 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-hms-dt
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 1:00:00 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-float-duration
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 2:05\.5 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-float-gain
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 2:05\.5 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-sexagesimal-float-dt
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 2:05\.5 is read by YAML 1\.1 as the base-60 number'
- id: yaml11-octal-010-duration
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 010 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-010-gain
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 010 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-010-dt
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 010 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-neg-duration
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: \-010 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-neg-gain
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: \-010 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-neg-dt
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: \-010 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-007-duration
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 007 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-007-gain
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 007 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-007-dt
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 007 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-underscore-duration
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 0_10 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-underscore-gain
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 0_10 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-underscore-dt
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line \d+: 0_10 is read by YAML 1\.1 as the octal number'
- id: yaml11-octal-name
  family: recipe
  class: YAML 1.1 numbers
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'r\.yaml: line 1: 0100 is read by YAML 1\.1 as the octal number 64'
- id: yaml11-not-refused-quoted
  family: recipe
  class: YAML 1.1 numbers (accepted)
  command:
  - check
  - r.yaml
  exit: 2
  stderr: duration_s should be a number but is '1:30'
- id: yaml11-not-refused-hex
  family: recipe
  class: YAML 1.1 numbers (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: yaml11-not-refused-underscore
  family: recipe
  class: YAML 1.1 numbers (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: yaml11-not-refused-zero
  family: recipe
  class: YAML 1.1 numbers (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: merge-keys-controller
  family: recipe
  class: YAML merge keys (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: merge-keys-scenario
  family: recipe
  class: YAML merge keys (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: merge-keys-list
  family: recipe
  class: YAML merge keys (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: merge-keys-nested
  family: recipe
  class: YAML merge keys (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: merge-keys-block
  family: recipe
  class: YAML merge keys (accepted)
  command:
  - check
  - r.yaml
  exit: 0
  stderr: null
- id: merge-keys-run
  family: recipe
  class: YAML merge keys (accepted)
  command:
  - run
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: null
- id: merge-keys-duplicate-own-key
  family: recipe
  class: YAML merge keys misused
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*duplicate key 'K2'
- id: merge-keys-two-merge-keys
  family: recipe
  class: YAML merge keys misused
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*duplicate key '<<'
- id: merge-keys-merge-a-scalar
  family: recipe
  class: YAML merge keys misused
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*not valid YAML.*mapping or list of mappings for merging
- id: merge-keys-merge-unknown-alias
  family: recipe
  class: YAML merge keys misused
  command:
  - check
  - r.yaml
  exit: 2
  stderr: r\.yaml.*not valid YAML.*undefined alias
- id: duplicate-scenario-controller-0
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'scenarios\[0\]\.controllers\[1\]: ''kin'' is listed twice'
- id: duplicate-scenario-controller-1
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'scenarios\[0\]\.controllers\[1\]: ''kin'' is listed twice'
- id: duplicate-scenario-controller-2
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'scenarios\[0\]\.controllers\[2\]: ''kin'' is listed twice'
- id: duplicate-scenario-controller-3
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'scenarios\[0\]\.controllers\[2\]: ''dyn'' is listed twice'
- id: duplicate-controller-name-0
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'synthesize\.controllers\[1\]\.name: controller name ''kin'' is used twice'
- id: duplicate-controller-name-1
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'synthesize\.controllers\[1\]\.name: controller name ''Kin'' is used twice'
- id: duplicate-controller-name-2
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'synthesize\.controllers\[1\]\.name: controller name ''KIN'' is used twice'
- id: duplicate-scenario-name-0
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'scenarios\[1\]\.name: scenario name ''s'' is used twice'
- id: duplicate-scenario-name-1
  family: recipe
  class: duplicate names
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 'scenarios\[1\]\.name: scenario name ''S'' is used twice'
- id: duplicate-log-0
  family: recipe
  class: duplicate names
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: 'identify\.logs\[1\]: .*flight\.csv is the log of identify\.logs\[0\] again'
- id: duplicate-log-1
  family: recipe
  class: duplicate names
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: 'identify\.logs\[1\]: .*flight\.csv is the log of identify\.logs\[0\] again'
- id: duplicate-log-2
  family: recipe
  class: duplicate names
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: 'identify\.logs\[1\]: .*flight\.csv is the log of identify\.logs\[0\] again'
- id: duplicate-log-3
  family: recipe
  class: duplicate names
  command:
  - identify
  - r.yaml
  exit: 2
  stderr: 'identify\.validation_logs\[0\]: .*flight\.csv is the log of identify\.logs\[0\] again'
- id: trace-names-separator-0
  family: recipe
  class: names with '__' (accepted)
  command:
  - run
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: null
- id: trace-names-separator-1
  family: recipe
  class: names with '__' (accepted)
  command:
  - run
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: null
- id: out-user-file-identify
  family: cli/out
  class: user file in --out
  command:
  - identify
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: keep.*did not write.*notes\.txt
  setup:
    user_file: keep/notes.txt
- id: out-is-file-identify
  family: cli/out
  class: --out is a file
  command:
  - identify
  - r.yaml
  - --out
  - f
  exit: 2
  stderr: '\bf: exists and is not a folder'
  setup:
    user_file: f
- id: out-user-file-synthesize
  family: cli/out
  class: user file in --out
  command:
  - synthesize
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: keep.*did not write.*notes\.txt
  setup:
    user_file: keep/notes.txt
- id: out-is-file-synthesize
  family: cli/out
  class: --out is a file
  command:
  - synthesize
  - r.yaml
  - --out
  - f
  exit: 2
  stderr: '\bf: exists and is not a folder'
  setup:
    user_file: f
- id: out-user-file-validate
  family: cli/out
  class: user file in --out
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  - --out
  - keep
  exit: 2
  stderr: keep.*did not write.*notes\.txt
  setup:
    user_file: keep/notes.txt
- id: out-is-file-validate
  family: cli/out
  class: --out is a file
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  - --out
  - f
  exit: 2
  stderr: '\bf: exists and is not a folder'
  setup:
    user_file: f
- id: out-user-file-run
  family: cli/out
  class: user file in --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: keep.*did not write.*notes\.txt
  setup:
    user_file: keep/notes.txt
- id: out-is-file-run
  family: cli/out
  class: --out is a file
  command:
  - run
  - r.yaml
  - --out
  - f
  exit: 2
  stderr: '\bf: exists and is not a folder'
  setup:
    user_file: f
- id: out-user-file-run-force
  family: cli/out
  class: user file in --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 2
  stderr: keep.*did not write
  setup:
    user_file: keep/synthesize/notes.txt
- id: out-user-file-in-run-stage
  family: cli/out
  class: user file in --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 2
  stderr: keep/synthesize.*did not write.*notes\.txt
  setup:
    user_file: keep/synthesize/notes.txt
- id: out-under-file
  family: cli/out
  class: --out under a file
  command:
  - synthesize
  - r.yaml
  - --out
  - f/sub
  exit: 2
  stderr: 'f/sub: f is not a folder'
  setup:
    user_file: f
- id: out-dot
  family: cli/out
  class: --out '.'
  command:
  - synthesize
  - r.yaml
  - --out
  - .
  exit: 2
  stderr: did not write
- id: out-dot-run
  family: cli/out
  class: --out '.'
  command:
  - run
  - r.yaml
  - --out
  - .
  exit: 2
  stderr: did not write
- id: out-empty
  family: cli/out
  class: --out ''
  command:
  - synthesize
  - r.yaml
  - --out
  - ''
  exit: 2
  stderr: --out
- id: out-empty-identify
  family: cli/out
  class: --out ''
  command:
  - identify
  - r.yaml
  - --out
  - ''
  exit: 2
  stderr: --out
- id: out-unwritable
  family: cli/out
  class: unwritable --out
  command:
  - synthesize
  - r.yaml
  - --out
  - /proc/quadsyn-out
  exit: 2
  stderr: /proc/quadsyn-out.*cannot
- id: out-dev-null-child
  family: cli/out
  class: --out under a file
  command:
  - synthesize
  - r.yaml
  - --out
  - /dev/null/x
  exit: 2
  stderr: /dev/null
- id: out-too-long
  family: cli/out
  class: unwritable --out
  command:
  - synthesize
  - r.yaml
  - --out
  - oooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooooo
  exit: 2
  stderr: ooo
- id: export-user-file
  family: cli/out
  class: user file in --out
  command:
  - export
  - ../_shared/ctrl/kin.yaml
  - --out
  - keep
  exit: 2
  stderr: keep.*notes\.txt
  setup:
    user_file: keep/notes.txt
- id: export-out-file
  family: cli/out
  class: --out is a file
  command:
  - export
  - ../_shared/ctrl/kin.yaml
  - --out
  - f
  exit: 2
  stderr: \bf\b.*not a folder
  setup:
    user_file: f
- id: export-controller-with-format
  family: cli/out
  class: field types
  command:
  - export
  - ../_shared/ctrl/kin.yaml
  - --format
  - json
  - --out
  - o
  exit: 2
  stderr: 'kin\.yaml: is a controller \(type ''kinematic''\); --format writes a model'
- id: export-controller-dev-null
  family: cli/out
  class: file kinds
  command:
  - export
  - /dev/null
  - --out
  - o
  exit: 2
  stderr: '/dev/null: is not a regular file'
- id: csv-velocities-x2
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: 'u_l: the logged velocity is .*x2\?'
- id: csv-velocities-x0.5
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: 'u_l: the logged velocity is .*x0\.5\?'
- id: csv-velocities-x1.6
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: 'u_l: the logged velocity is .*(scaled by 1\.\d+|x2)\?'
- id: csv-velocities-x3.6
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 'u_l: the logged velocity is .*in km/h \(x3\.6\)\?'
- id: csv-velocities-x10
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 'u_l: the logged velocity is .*x10\?'
- id: csv-velocities-x1000
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 'u_l: the logged velocity is .*in mm/s'
- id: csv-velocities-x-1
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 'u_l: the logged velocity is .*opposite sign'
- id: csv-yaw-rate-degrees
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 'omega: .*are the yaw rates in degrees'
- id: csv-commands-x10
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: u_l's static gain 1/C is .*are the commands x10\?
- id: csv-commands-x100
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 0
  stderr: u_l's static gain 1/C is .*are the commands x100\?
- id: csv-same-log-twice
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: identify\.logs\[1\] \(.*copy\.csv\) holds the same log as identify\.logs\[0\]
- id: csv-validation-is-training
  family: csv
  class: unit mistakes
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: identify\.validation_logs\[0\] .* holds the same log as identify\.logs\[0\]
- id: log-sparse-2gb-csv
  family: csv
  class: oversized and garbage logs
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 2,048 MB, more than the 512 MB
  setup:
    sparse:
      log.csv: 2147483648
  note: the file is extended to its size at test time (a sparse hole)
- id: log-sparse-600mb-mat
  family: mat
  class: oversized and garbage logs
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 600 MB, more than the 512 MB
  setup:
    sparse:
      log.mat: 629145600
  note: the file is extended to its size at test time (a sparse hole)
- id: log-sparse-1tb-ulg
  family: ulog
  class: oversized and garbage logs
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 1,048,576 MB, more than
  setup:
    sparse:
      log.ulg: 1099511627776
  note: the file is extended to its size at test time (a sparse hole)
- id: log-header-then-nul
  family: csv
  class: oversized and garbage logs
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: holds NUL bytes
  setup:
    sparse:
      log.csv: 535822336
  note: the file is extended to its size at test time (a sparse hole)
- id: log-nul-mat
  family: mat
  class: oversized and garbage logs
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: starts with 4096 NUL bytes
  setup:
    sparse:
      log.mat: 314572800
  note: the file is extended to its size at test time (a sparse hole)
- id: log-nul-ulg
  family: ulog
  class: oversized and garbage logs
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: starts with 4096 NUL bytes
  setup:
    sparse:
      log.ulg: 314572800
  note: the file is extended to its size at test time (a sparse hole)
- id: csv-control-bytes
  family: csv
  class: oversized and garbage logs
  command:
  - identify
  - r.yaml
  - --out
  - out
  exit: 2
  stderr: 'control characters: not a text CSV'
- id: sweep-runs-1e21
  family: recipe
  class: unbounded work
  command:
  - check
  - r.yaml
  exit: 2
  stderr: validate\.sweep\.runs should be (at most 10000|an integer)
- id: sweep-runs-100000
  family: recipe
  class: unbounded work
  command:
  - check
  - r.yaml
  exit: 2
  stderr: validate\.sweep\.runs should be (at most 10000|an integer)
- id: sweep-runs-10000000
  family: recipe
  class: unbounded work
  command:
  - check
  - r.yaml
  exit: 2
  stderr: validate\.sweep\.runs should be (at most 10000|an integer)
- id: cli-runs-1000000000-validate
  family: recipe
  class: unbounded work
  command:
  - validate
  - r.yaml
  - --runs
  - '1000000000'
  - --out
  - out
  exit: 2
  stderr: --runs should be at most 10,000
- id: cli-runs-1000000000-run
  family: recipe
  class: unbounded work
  command:
  - run
  - r.yaml
  - --runs
  - '1000000000'
  - --out
  - out
  exit: 2
  stderr: --runs should be at most 10,000
- id: cli-runs-10001-validate
  family: recipe
  class: unbounded work
  command:
  - validate
  - r.yaml
  - --runs
  - '10001'
  - --out
  - out
  exit: 2
  stderr: --runs should be at most 10,000
- id: cli-runs-10001-run
  family: recipe
  class: unbounded work
  command:
  - run
  - r.yaml
  - --runs
  - '10001'
  - --out
  - out
  exit: 2
  stderr: --runs should be at most 10,000
- id: scenario-51-controllers
  family: recipe
  class: unbounded work
  command:
  - check
  - r.yaml
  exit: 2
  stderr: scenarios\[0\]\.controllers has 51 names, more than 50
- id: recipe-101-controllers
  family: recipe
  class: unbounded work
  command:
  - check
  - r.yaml
  exit: 2
  stderr: synthesize\.controllers has 101 entries, more than the 100
- id: recipe-101-scenarios
  family: recipe
  class: unbounded work
  command:
  - check
  - r.yaml
  exit: 2
  stderr: validate\.scenarios has 101 scenarios, more than the 100
- id: sweep-150000-flights
  family: recipe
  class: unbounded work
  command:
  - check
  - r.yaml
  exit: 2
  stderr: 150,000 flights, more than the 100,000
- id: scheduler-no-port
  family: recipe
  class: bad cluster address
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  - --runs
  - '2'
  - --out
  - out
  - --backend
  - dask
  - --scheduler
  - tcp://127.0.0.1:port
  exit: 2
  stderr: '^error: --scheduler .*is not a Dask scheduler address'
- id: scheduler-http
  family: recipe
  class: bad cluster address
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  - --runs
  - '2'
  - --out
  - out
  - --backend
  - dask
  - --scheduler
  - http://127.0.0.1:8786
  exit: 2
  stderr: '^error: --scheduler .*unknown address scheme ''http'''
- id: scheduler-port-70000
  family: recipe
  class: bad cluster address
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  - --runs
  - '2'
  - --out
  - out
  - --backend
  - dask
  - --scheduler
  - tcp://127.0.0.1:70000
  exit: 2
  stderr: '^error: --scheduler .*port 70000 is out of range'
- id: connect-timeout-nan
  family: recipe
  class: bad cluster address
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  - --runs
  - '2'
  - --out
  - out
  - --backend
  - dask
  - --scheduler
  - tcp://127.0.0.1:1
  - --connect-timeout
  - nan
  exit: 2
  stderr: --connect-timeout should be seconds
- id: connect-timeout--1
  family: recipe
  class: bad cluster address
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  - --runs
  - '2'
  - --out
  - out
  - --backend
  - dask
  - --scheduler
  - tcp://127.0.0.1:1
  - --connect-timeout
  - '-1'
  exit: 2
  stderr: --connect-timeout should be seconds
- id: manifest-foreign-text
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: 'my notes about this flight

        '
- id: manifest-foreign-empty
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: ''
- id: manifest-foreign-empty-object
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{}

        '
- id: manifest-foreign-empty-object-force
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{}

        '
- id: manifest-foreign-list
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '[1, 2, 3]

        '
- id: manifest-foreign-stages-only
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"stages": {}}

        '
- id: manifest-foreign-stages-only-force
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"stages": {}}

        '
- id: manifest-foreign-format-key
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"format": 1, "stages": {"identify": {}}}

        '
- id: manifest-foreign-marker-string
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"quadsyn_run": "1", "stages": {}}

        '
- id: manifest-foreign-marker-zero
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"quadsyn_run": 0, "stages": {}}

        '
- id: manifest-foreign-marker-float
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"quadsyn_run": 1.0, "stages": {}}

        '
- id: manifest-foreign-stage-keys
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"identify": "done", "validate": {"by": "me"}}

        '
- id: manifest-foreign-earlier-layout-no-folder
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"synthesize": {"inputs": "0000000000000000000000000000000000000000000000000000000000000000",
        "outputs": {}}}'
- id: manifest-foreign-npm
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: '{"name": "flight-tools", "version": "1.0.0", "dependencies": {}}

        '
- id: manifest-foreign-latin1
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: .*(not a quadsyn run manifest|quadsyn_run should be).*choose another --out'
  setup:
    user_files:
      keep/manifest.json: "caf\xE9 \xFE\xFF\n"
- id: manifest-newer-format
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: quadsyn_run is 7 but this quadsyn writes run folders of format 1'
  setup:
    user_files:
      keep/manifest.json: '{"quadsyn_run": 7, "stages": {}}

        '
- id: manifest-is-folder
  family: cli/out
  class: foreign manifest.json in run --out
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep/manifest\.json: is not a regular file'
  setup:
    user_files:
      keep/manifest.json/notes.txt: 'the user''s notes: quadsyn must never remove them

        '
- id: report-out-user-thesis-tex
  family: cli/out
  class: user file as report --out
  command:
  - report
  - a
  - b
  - --out
  - thesis.tex
  exit: 2
  stderr: 'thesis\.tex: exists and is not a compare page quadsyn wrote'
  setup:
    runs:
    - a
    - b
    user_files:
      thesis.tex: '\documentclass{article}

        \begin{document}my thesis\end{document}

        '
- id: report-out-user-report-compare-html
  family: cli/out
  class: user file as report --out
  command:
  - report
  - a
  - b
  exit: 2
  stderr: 'report\-compare\.html: exists and is not a compare page quadsyn wrote'
  setup:
    runs:
    - a
    - b
    user_files:
      report-compare.html: '<!doctype html><html><head><title>mine</title></head><body>my comparison</body></html>

        '
- id: report-out-user-results-html
  family: cli/out
  class: user file as report --out
  command:
  - report
  - a
  - b
  - --out
  - results.html
  exit: 2
  stderr: 'results\.html: exists and is not a compare page quadsyn wrote'
  setup:
    runs:
    - a
    - b
    user_files:
      results.html: "<html><head></head><body>quadsyn report \u2014 runs side by side</body></html>\n"
- id: report-out-user-validate-page-html
  family: cli/out
  class: user file as report --out
  command:
  - report
  - a
  - b
  - --out
  - validate-page.html
  exit: 2
  stderr: 'validate\-page\.html: exists and is not a compare page quadsyn wrote'
  setup:
    runs:
    - a
    - b
    user_files:
      validate-page.html: '<!doctype html><html><head><meta charset=''utf-8''><meta name=''generator''
        content=''quadsyn validate page, format 1''></head><body></body></html>

        '
- id: report-out-user-marker-in-body-html
  family: cli/out
  class: user file as report --out
  command:
  - report
  - a
  - b
  - --out
  - marker-in-body.html
  exit: 2
  stderr: 'marker\-in\-body\.html: exists and is not a compare page quadsyn wrote'
  setup:
    runs:
    - a
    - b
    user_files:
      marker-in-body.html: '<html><head></head><body><meta name=''generator'' content=''quadsyn compare
        page, format 1''></body></html>

        '
- id: report-out-user-notes-md
  family: cli/out
  class: user file as report --out
  command:
  - report
  - a
  - b
  - --out
  - notes.md
  exit: 2
  stderr: 'notes\.md: exists and is not a compare page quadsyn wrote'
  setup:
    runs:
    - a
    - b
    user_files:
      notes.md: '# notes

        '
- id: report-out-user-empty-html
  family: cli/out
  class: user file as report --out
  command:
  - report
  - a
  - b
  - --out
  - empty.html
  exit: 2
  stderr: 'empty\.html: exists and is not a compare page quadsyn wrote'
  setup:
    runs:
    - a
    - b
    user_files:
      empty.html: ''
- id: report-out-own-page
  family: cli/out
  class: user file as report --out
  command:
  - report
  - a
  - b
  - --out
  - cmp.html
  exit: 0
  stderr: null
  setup:
    runs:
    - a
    - b
  note: quadsyn's own earlier side-by-side page (its marker) is replaced
- id: run-force-keeps-synthesize-old
  family: cli/out
  class: user folder named like quadsyn's backup
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 0
  stderr: null
  setup:
    user_files:
      keep/.synthesize.old/notes.txt: 'the user''s notes: quadsyn must never remove them

        '
  note: the run succeeds and the user's folder stays as it was
- id: run-force-keeps-validate-old
  family: cli/out
  class: user folder named like quadsyn's backup
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 0
  stderr: null
  setup:
    user_files:
      keep/.validate.old/notes.txt: 'the user''s notes: quadsyn must never remove them

        '
  note: the run succeeds and the user's folder stays as it was
- id: run-force-keeps-synthesize-random
  family: cli/out
  class: user folder named like quadsyn's backup
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 0
  stderr: null
  setup:
    user_files:
      keep/.synthesize.k2v9x1/notes.txt: 'the user''s notes: quadsyn must never remove them

        '
  note: the run succeeds and the user's folder stays as it was
- id: run-force-keeps-bare-pid-mark
  family: cli/out
  class: user folder named like quadsyn's backup
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 0
  stderr: null
  setup:
    user_files:
      keep/.synthesize.u1s2r3/notes.txt: 'the user''s notes: quadsyn must never remove them

        '
  note: the run succeeds and the user's folder stays as it was
- id: run-force-keeps-copied-mark
  family: cli/out
  class: user folder named like quadsyn's backup
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 0
  stderr: null
  setup:
    user_files:
      keep/.validate.c0p1ed/notes.txt: 'the user''s notes: quadsyn must never remove them

        '
  note: the run succeeds and the user's folder stays as it was
- id: run-force-keeps-stamped-old
  family: cli/out
  class: user folder named like quadsyn's backup
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 0
  stderr: null
  setup:
    user_files:
      keep/.synthesize.old/notes.txt: 'the user''s notes: quadsyn must never remove them

        '
  note: the run succeeds and the user's folder stays as it was
- id: second-writer-run
  family: cli/out
  class: second writer on one folder
  command:
  - run
  - r.yaml
  - --out
  - keep
  exit: 2
  stderr: 'keep: is being written by quadsyn \(pid \d+\); wait for it or choose another --out'
  setup:
    lock:
    - keep
- id: second-writer-run-force
  family: cli/out
  class: second writer on one folder
  command:
  - run
  - r.yaml
  - --out
  - keep
  - --force
  exit: 2
  stderr: 'keep: is being written by quadsyn \(pid \d+\); wait for it or choose another --out'
  setup:
    lock:
    - keep
- id: second-writer-synthesize
  family: cli/out
  class: second writer on one folder
  command:
  - synthesize
  - r.yaml
  - --out
  - keep/synthesize
  exit: 2
  stderr: 'keep: is being written by quadsyn \(pid \d+\); wait for it or choose another --out'
  setup:
    lock:
    - keep
- id: second-writer-validate
  family: cli/out
  class: second writer on one folder
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  - --out
  - keep/validate
  exit: 2
  stderr: 'keep: is being written by quadsyn \(pid \d+\); wait for it or choose another --out'
  setup:
    lock:
    - keep
- id: second-writer-validate-default
  family: cli/out
  class: second writer on one folder
  command:
  - validate
  - r.yaml
  - --controllers
  - ../_shared/ctrl
  exit: 2
  stderr: 'runs/c: is being written by quadsyn \(pid \d+\); wait for it or choose another --out'
  setup:
    lock:
    - runs/c
- id: second-writer-identify
  family: cli/out
  class: second writer on one folder
  command:
  - identify
  - i.yaml
  - --out
  - keep/identify
  exit: 2
  stderr: 'keep: is being written by quadsyn \(pid \d+\); wait for it or choose another --out'
  setup:
    lock:
    - keep
- id: second-writer-export
  family: cli/out
  class: second writer on one folder
  command:
  - export
  - ../_shared/ctrl/kin.yaml
  - --out
  - keep/c
  exit: 2
  stderr: 'keep: is being written by quadsyn \(pid \d+\); wait for it or choose another --out'
  setup:
    lock:
    - keep
- id: second-writer-report
  family: cli/out
  class: second writer on one folder
  command:
  - report
  - a
  - b
  - --out
  - keep/cmp.html
  exit: 2
  stderr: 'keep: is being written by quadsyn \(pid \d+\); wait for it or choose another --out'
  setup:
    lock:
    - keep
    runs:
    - a
    - b
