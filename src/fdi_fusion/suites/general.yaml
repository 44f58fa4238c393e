# Generalisation suite (issue 12, item 5): every fault kind on every lane (both hydraulic systems
# for the cylinder faults), three onsets, three excitation profiles, five seeds, a small and a
# large magnitude, abrupt and incipient (2 s ramp). Nothing is tuned to it: the full suite
# (full.yaml: one lane and one onset per kind, the pilot profile and the quiet hold, three seeds)
# is where the decisions were developed; this one asks whether they carry over.
#
# Not a full product (that would be 2 x 4 x 3 x 3 x 5 = 360 runs per kind): each lane of a kind
# gets one profile and one onset, rotated from kind to kind so that every lane meets every
# profile and every onset across the kinds, and every kind meets every profile and onset:
#   lane L of the k-th lane kind: profile (L + k) mod 3, onset (L + 2k) mod 3 (pilot, sweep,
#   steps; 2.0, 2.45, 3.3 s); the valve and cylinder kinds: each profile (and system) once.
# The onsets: 2.0 s is on an edge of the steps profile (its demand jumps every 0.5 s), 2.45 s
# just before one, 3.3 s between two. The healthy section is short (15 min): the 2 h of healthy
# operation with coil heating on every profile are healthy_2h.yaml's, the two-fault runs multi.yaml's.
# 980 fault runs, 27 min on two cores (1633 s, 2026-12-24):
#   ros2_ws/run fdi_fusion fdi_evaluate src/fdi_fusion/suites/general.yaml --jobs 2
# The thresholds are issue 12's targets, so the tool names every one the code misses.
name: general
duration: 6.0
durations: {damping: 14.0, edge_wear: 14.0}
onset: 2.0
seeds: [1, 2, 3, 4, 5]
scheme: adaptive
profiles:
  pilot: {type: pilot, amplitude: 0.01}
  # 0.5 -> 5 Hz over 16 s (the longest run): the slow start moves the ram, the fast end the spool
  sweep: {type: sweep, duration: 16.0, amplitude: 0.004, f0: 0.5, f1: 5.0}
  steps: {type: step, amplitude: 0.005, period: 1.0}
faults:
  - {kind: sensor_bias, lanes: [1], magnitudes: [0.2, 0.5], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.45]}
  - {kind: sensor_bias, lanes: [2], magnitudes: [0.2, 0.5], ramps: [0.0, 2.0], profiles: [steps], onsets: [3.3]}
  - {kind: sensor_bias, lanes: [3], magnitudes: [0.2, 0.5], ramps: [0.0, 2.0], profiles: [pilot], onsets: [2.0]}
  - {kind: sensor_bias, lanes: [4], magnitudes: [0.2, 0.5], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.45]}
  - {kind: spool_sensor, lanes: [1], magnitudes: [2.0e-5, 5.0e-5], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.0]}
  - {kind: spool_sensor, lanes: [2], magnitudes: [2.0e-5, 5.0e-5], ramps: [0.0, 2.0], profiles: [pilot], onsets: [2.45]}
  - {kind: spool_sensor, lanes: [3], magnitudes: [2.0e-5, 5.0e-5], ramps: [0.0, 2.0], profiles: [sweep], onsets: [3.3]}
  - {kind: spool_sensor, lanes: [4], magnitudes: [2.0e-5, 5.0e-5], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.0]}
  - {kind: sensor_scale, lanes: [1], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [pilot], onsets: [3.3]}
  - {kind: sensor_scale, lanes: [2], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.0]}
  - {kind: sensor_scale, lanes: [3], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.45]}
  - {kind: sensor_scale, lanes: [4], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [pilot], onsets: [3.3]}
  - {kind: sensor_hard, lanes: [1], magnitudes: [0.0, 10.0], profiles: [sweep], onsets: [2.45]}
  - {kind: sensor_hard, lanes: [2], magnitudes: [0.0, 10.0], profiles: [steps], onsets: [3.3]}
  - {kind: sensor_hard, lanes: [3], magnitudes: [0.0, 10.0], profiles: [pilot], onsets: [2.0]}
  - {kind: sensor_hard, lanes: [4], magnitudes: [0.0, 10.0], profiles: [sweep], onsets: [2.45]}
  - {kind: coil_short, lanes: [1], magnitudes: [0.3, 0.5], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.0]}
  - {kind: coil_short, lanes: [2], magnitudes: [0.3, 0.5], ramps: [0.0, 2.0], profiles: [pilot], onsets: [2.45]}
  - {kind: coil_short, lanes: [3], magnitudes: [0.3, 0.5], ramps: [0.0, 2.0], profiles: [sweep], onsets: [3.3]}
  - {kind: coil_short, lanes: [4], magnitudes: [0.3, 0.5], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.0]}
  - {kind: coil_break, lanes: [1], magnitudes: [1.0], profiles: [pilot], onsets: [3.3]}
  - {kind: coil_break, lanes: [2], magnitudes: [1.0], profiles: [sweep], onsets: [2.0]}
  - {kind: coil_break, lanes: [3], magnitudes: [1.0], profiles: [steps], onsets: [2.45]}
  - {kind: coil_break, lanes: [4], magnitudes: [1.0], profiles: [pilot], onsets: [3.3]}
  - {kind: coil_resistance, lanes: [1], magnitudes: [0.4, 0.8], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.45]}
  - {kind: coil_resistance, lanes: [2], magnitudes: [0.4, 0.8], ramps: [0.0, 2.0], profiles: [steps], onsets: [3.3]}
  - {kind: coil_resistance, lanes: [3], magnitudes: [0.4, 0.8], ramps: [0.0, 2.0], profiles: [pilot], onsets: [2.0]}
  - {kind: coil_resistance, lanes: [4], magnitudes: [0.4, 0.8], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.45]}
  - {kind: coil_voltage, lanes: [1], magnitudes: [1.0, 2.0], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.0]}
  - {kind: coil_voltage, lanes: [2], magnitudes: [1.0, 2.0], ramps: [0.0, 2.0], profiles: [pilot], onsets: [2.45]}
  - {kind: coil_voltage, lanes: [3], magnitudes: [1.0, 2.0], ramps: [0.0, 2.0], profiles: [sweep], onsets: [3.3]}
  - {kind: coil_voltage, lanes: [4], magnitudes: [1.0, 2.0], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.0]}
  - {kind: current_sensor, lanes: [1], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [pilot], onsets: [3.3]}
  - {kind: current_sensor, lanes: [2], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.0]}
  - {kind: current_sensor, lanes: [3], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.45]}
  - {kind: current_sensor, lanes: [4], magnitudes: [0.05, 0.1], ramps: [0.0, 2.0], profiles: [pilot], onsets: [3.3]}
  - {kind: valve_friction, lanes: [0], magnitudes: [2.5, 4.0], ramps: [0.0, 2.0], profiles: [pilot], onsets: [2.45]}
  - {kind: valve_friction, lanes: [0], magnitudes: [2.5, 4.0], ramps: [0.0, 2.0], profiles: [sweep], onsets: [3.3]}
  - {kind: valve_friction, lanes: [0], magnitudes: [2.5, 4.0], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.0]}
  - {kind: damping, lanes: [0], magnitudes: [3.0, 5.0], ramps: [0.0, 2.0], profiles: [pilot], onsets: [3.3]}
  - {kind: damping, lanes: [0], magnitudes: [3.0, 5.0], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.0]}
  - {kind: damping, lanes: [0], magnitudes: [3.0, 5.0], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.45]}
  - {kind: inner_leakage, lanes: [1], magnitudes: [5.0, 20.0], ramps: [0.0, 2.0], profiles: [pilot], onsets: [2.45]}
  - {kind: inner_leakage, lanes: [1], magnitudes: [5.0, 20.0], ramps: [0.0, 2.0], profiles: [sweep], onsets: [3.3]}
  - {kind: inner_leakage, lanes: [1], magnitudes: [5.0, 20.0], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.0]}
  - {kind: inner_leakage, lanes: [2], magnitudes: [5.0, 20.0], ramps: [0.0, 2.0], profiles: [pilot], onsets: [3.3]}
  - {kind: inner_leakage, lanes: [2], magnitudes: [5.0, 20.0], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.0]}
  - {kind: inner_leakage, lanes: [2], magnitudes: [5.0, 20.0], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.45]}
  - {kind: edge_wear, lanes: [1], magnitudes: [1.5e-5, 2.0e-5], ramps: [0.0, 2.0], profiles: [pilot], onsets: [3.3]}
  - {kind: edge_wear, lanes: [1], magnitudes: [1.5e-5, 2.0e-5], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.0]}
  - {kind: edge_wear, lanes: [1], magnitudes: [1.5e-5, 2.0e-5], ramps: [0.0, 2.0], profiles: [steps], onsets: [2.45]}
  - {kind: edge_wear, lanes: [2], magnitudes: [1.5e-5, 2.0e-5], ramps: [0.0, 2.0], profiles: [pilot], onsets: [2.0]}
  - {kind: edge_wear, lanes: [2], magnitudes: [1.5e-5, 2.0e-5], ramps: [0.0, 2.0], profiles: [sweep], onsets: [2.45]}
  - {kind: edge_wear, lanes: [2], magnitudes: [1.5e-5, 2.0e-5], ramps: [0.0, 2.0], profiles: [steps], onsets: [3.3]}
healthy: {duration: 60.0}
thresholds:
  detection_rate: 1.0
  isolation_accuracy: 0.99
  class_accuracy: 0.95
  false_alarms_per_hour: 0.0
