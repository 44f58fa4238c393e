# CI-sized evaluation suite (bash tests/run_all.sh runs it): one abrupt run per fault class of
# DESIGN 5 on the pilot-like profile, an incipient LVDT bias, and a healthy run for false alarms.
# About 3-4 min on two cores. Format: docs/evaluation.md.
name: ci
duration: 6.0
durations: {damping: 14.0, edge_wear: 14.0}
onset: 2.0
seeds: [9]
scheme: adaptive
profiles:
  pilot: {type: pilot, amplitude: 0.01}
faults:
  - {kind: sensor_bias, lanes: [1], magnitudes: [0.5], ramps: [0.0, 1.0]}
  - {kind: spool_sensor, lanes: [3], magnitudes: [5.0e-5]}
  - {kind: sensor_scale, lanes: [2], magnitudes: [0.1]}
  - {kind: sensor_hard, lanes: [4], magnitudes: [0.0]}
  - {kind: coil_short, lanes: [2], magnitudes: [0.5]}
  - {kind: coil_break, lanes: [3], magnitudes: [1.0]}
  - {kind: coil_resistance, lanes: [4], magnitudes: [0.5]}
  - {kind: coil_voltage, lanes: [1], magnitudes: [2.0]}
  - {kind: current_sensor, lanes: [2], magnitudes: [0.1]}
  - {kind: valve_friction, lanes: [0], magnitudes: [3.0]}
  - {kind: damping, lanes: [0], magnitudes: [3.0]}
  - {kind: inner_leakage, lanes: [1], magnitudes: [10.0]}
  - {kind: edge_wear, lanes: [2], magnitudes: [2.0e-5]}
healthy: {duration: 30.0}
thresholds:
  class_accuracy: 0.9
  false_alarms_per_hour: 0.0
