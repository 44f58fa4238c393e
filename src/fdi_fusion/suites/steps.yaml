# Every fault kind under demands other than the pilot (issue 12, item 5): 5 mm ram steps every
# second (each a 28 V coil voltage jump, the valve fully open for some 50 ms) and a 1 Hz sine, on
# other lanes than the full suite's, onset between two steps. Two seeds; 120 s of healthy operation
# per profile and seed. Some 5 min on two cores:
#   ros2_ws/run fdi_fusion fdi_evaluate src/fdi_fusion/suites/steps.yaml
name: steps
duration: 8.0
durations: {damping: 16.0, edge_wear: 16.0}
onset: 2.3
seeds: [1, 2]
scheme: adaptive
profiles:
  steps: {type: step, amplitude: 0.005, period: 1.0}
  sine: {type: sine, amplitude: 0.005, frequency: 1.0}
faults:
  - {kind: sensor_bias, lanes: [2], magnitudes: [0.5]}
  - {kind: spool_sensor, lanes: [4], magnitudes: [5.0e-5]}
  - {kind: sensor_scale, lanes: [3], magnitudes: [0.1]}
  - {kind: sensor_hard, lanes: [1], magnitudes: [10.0]}
  - {kind: coil_short, lanes: [1], magnitudes: [0.5]}
  - {kind: coil_break, lanes: [4], magnitudes: [1.0]}
  - {kind: coil_resistance, lanes: [3], magnitudes: [0.5]}
  - {kind: coil_voltage, lanes: [2], magnitudes: [2.0]}
  - {kind: current_sensor, lanes: [3], magnitudes: [0.1]}
  - {kind: valve_friction, lanes: [0], magnitudes: [3.0]}
  - {kind: damping, lanes: [0], magnitudes: [3.0]}
  - {kind: inner_leakage, lanes: [2], magnitudes: [10.0]}
  - {kind: edge_wear, lanes: [1], magnitudes: [2.0e-5]}
healthy: {duration: 120.0}
