# CI-sized evaluation suite (bash tests/run_all.sh runs it): one abrupt run per fault class of
# DESIGN 5 on the pilot-like profile, an incipient LVDT bias, four faults also in a quiet hold
# (no input excitation: Table 3's last column), and a healthy run per profile for false alarms.
# About 2 min on two cores. Format: docs/evaluation.md.
name: ci
duration: 6.0
durations: {damping: 14.0, edge_wear: 14.0}
onset: 2.0
seeds: [9]
scheme: adaptive
profiles:
  pilot: {type: pilot, amplitude: 0.01}
  hold: {type: hold, value: 0.002}
faults:
  - {kind: sensor_bias, lanes: [1], magnitudes: [0.5], ramps: [0.0, 1.0], profiles: [pilot]}
  - {kind: sensor_bias, lanes: [1], magnitudes: [0.5], profiles: [hold]}
  - {kind: spool_sensor, lanes: [3], magnitudes: [5.0e-5], profiles: [pilot]}
  - {kind: sensor_scale, lanes: [2], magnitudes: [0.1], profiles: [pilot]}
  - {kind: sensor_hard, lanes: [4], magnitudes: [0.0], profiles: [pilot]}
  - {kind: coil_short, lanes: [2], magnitudes: [0.5], profiles: [pilot, hold]}
  - {kind: coil_break, lanes: [3], magnitudes: [1.0], profiles: [pilot]}
  - {kind: coil_resistance, lanes: [4], magnitudes: [0.5], profiles: [pilot]}
  - {kind: coil_voltage, lanes: [1], magnitudes: [2.0], profiles: [pilot]}
  - {kind: current_sensor, lanes: [2], magnitudes: [0.1], profiles: [pilot]}
  - {kind: valve_friction, lanes: [0], magnitudes: [3.0], profiles: [pilot, hold]}
  - {kind: damping, lanes: [0], magnitudes: [3.0], profiles: [pilot]}
  - {kind: inner_leakage, lanes: [1], magnitudes: [10.0], profiles: [pilot, hold]}
  - {kind: edge_wear, lanes: [2], magnitudes: [2.0e-5], profiles: [pilot]}
healthy: {duration: 30.0}
thresholds:
  class_accuracy: 0.9
  false_alarms_per_hour: 0.0
