# Full evaluation suite: every fault kind of DESIGN 5 at two magnitudes, abrupt and incipient
# (2 s ramp) where the kind can be incipient, three seeds, on the pilot-like profile; five kinds
# also in a quiet hold (no input excitation: Table 3's last column), the open coil on every lane;
# 120 s of healthy operation
# per profile and seed for the false-alarm rate. About 15 min on two cores; the last results are
# in docs/evaluation.md. Format: docs/evaluation.md.
name: full
duration: 6.0
durations: {damping: 14.0, edge_wear: 14.0}
onset: 2.0
seeds: [1, 2, 3]
scheme: adaptive
profiles:
  pilot: {type: pilot, amplitude: 0.01}
  hold: {type: hold, value: 0.002}
faults:
  - {kind: sensor_bias, lanes: [1], magnitudes: [0.2, 0.5], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: spool_sensor, lanes: [3], magnitudes: [2.0e-5, 5.0e-5], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: sensor_scale, lanes: [2], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: sensor_hard, lanes: [4], magnitudes: [0.0, 10.0], profiles: [pilot]}
  - {kind: coil_short, lanes: [2], magnitudes: [0.3, 0.5], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: coil_break, lanes: [1, 2, 3, 4], magnitudes: [1.0], profiles: [pilot, hold]}
  - {kind: coil_resistance, lanes: [4], magnitudes: [0.4, 0.8], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: coil_voltage, lanes: [1], magnitudes: [1.0, 2.0], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: current_sensor, lanes: [2], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: valve_friction, lanes: [0], magnitudes: [2.5, 4.0], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: damping, lanes: [0], magnitudes: [3.0, 5.0], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: inner_leakage, lanes: [1], magnitudes: [5.0, 20.0], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: edge_wear, lanes: [2], magnitudes: [1.5e-5, 2.0e-5], ramps: [0.0, 2.0], profiles: [pilot]}
  - {kind: sensor_bias, lanes: [1], magnitudes: [0.5], profiles: [hold]}
  - {kind: coil_short, lanes: [2], magnitudes: [0.5], profiles: [hold]}
  - {kind: valve_friction, lanes: [0], magnitudes: [3.0], profiles: [hold]}
  - {kind: inner_leakage, lanes: [1], magnitudes: [10.0], profiles: [hold]}
healthy: {duration: 120.0}
