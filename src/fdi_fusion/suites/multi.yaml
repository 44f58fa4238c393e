# Two faults in one run (issue 12, item 3): a second fault during the first one's aftermath
# (1.5 s after it: the DDV filter restarted without the first fault's gated sensor is still
# settling; 3 s after it) and after it (6 s), beside the same second faults alone at the same
# onsets. Each fault is scored from its own onset; the report's 'Multiple faults' table puts
# each second fault's delay beside its kind alone. 144 runs, some 2 min on two cores:
#   ros2_ws/run fdi_fusion fdi_evaluate src/fdi_fusion/suites/multi.yaml
name: multi
duration: 6.0
onset: 2.0
seeds: [1, 2, 3]
scheme: adaptive
profiles:
  pilot: {type: pilot, amplitude: 0.01}
faults:  # the second faults alone, at the second onsets
  - {kind: coil_short, lanes: [2], magnitudes: [0.5], onsets: [3.5, 5.0, 8.0]}
  - {kind: coil_voltage, lanes: [1], magnitudes: [2.0], onsets: [3.5, 5.0, 8.0]}
  - {kind: valve_friction, lanes: [0], magnitudes: [3.0], onsets: [3.5, 5.0, 8.0]}
  - {kind: sensor_bias, lanes: [4], magnitudes: [0.5], onsets: [3.5, 5.0, 8.0]}
  - {kind: coil_resistance, lanes: [4], magnitudes: [0.8], onsets: [3.5, 5.0, 8.0]}
  - {kind: sensor_bias, lanes: [1], magnitudes: [0.5], onsets: [3.5, 5.0, 8.0]}
  - {kind: sensor_bias, lanes: [2], magnitudes: [0.5], onsets: [3.5, 5.0, 8.0]}
  - {kind: current_sensor, lanes: [2], magnitudes: [0.1], onsets: [3.5, 5.0, 8.0]}
multi_faults:
  - name: lvdt bias then coil short at 5 s
    faults: [{kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0},
             {kind: coil_short, lane: 2, magnitude: 0.5, onset: 5.0}]
  - name: lvdt bias then coil short at 8 s
    faults: [{kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0},
             {kind: coil_short, lane: 2, magnitude: 0.5, onset: 8.0}]
  - name: current sensor then coil voltage at 5 s
    faults: [{kind: current_sensor, lane: 3, magnitude: 0.1, onset: 2.0},
             {kind: coil_voltage, lane: 1, magnitude: 2.0, onset: 5.0}]
  - name: current sensor then coil voltage at 8 s
    faults: [{kind: current_sensor, lane: 3, magnitude: 0.1, onset: 2.0},
             {kind: coil_voltage, lane: 1, magnitude: 2.0, onset: 8.0}]
  - name: lvdt scale then friction at 5 s
    faults: [{kind: sensor_scale, lane: 2, magnitude: 0.1, onset: 2.0},
             {kind: valve_friction, magnitude: 3.0, onset: 5.0}]
  - name: lvdt scale then friction at 8 s
    faults: [{kind: sensor_scale, lane: 2, magnitude: 0.1, onset: 2.0},
             {kind: valve_friction, magnitude: 3.0, onset: 8.0}]
  - name: coil short then lvdt bias at 5 s
    faults: [{kind: coil_short, lane: 2, magnitude: 0.5, onset: 2.0},
             {kind: sensor_bias, lane: 4, magnitude: 0.5, onset: 5.0}]
  - name: coil short then lvdt bias at 8 s
    faults: [{kind: coil_short, lane: 2, magnitude: 0.5, onset: 2.0},
             {kind: sensor_bias, lane: 4, magnitude: 0.5, onset: 8.0}]
  - name: spool sensor then coil resistance at 5 s
    faults: [{kind: spool_sensor, lane: 3, magnitude: 5.0e-5, onset: 2.0},
             {kind: coil_resistance, lane: 4, magnitude: 0.8, onset: 5.0}]
  - name: spool sensor then coil resistance at 8 s
    faults: [{kind: spool_sensor, lane: 3, magnitude: 5.0e-5, onset: 2.0},
             {kind: coil_resistance, lane: 4, magnitude: 0.8, onset: 8.0}]
  - name: friction then lvdt bias at 5 s
    faults: [{kind: valve_friction, magnitude: 3.0, onset: 2.0},
             {kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 5.0}]
  - name: friction then lvdt bias at 8 s
    faults: [{kind: valve_friction, magnitude: 3.0, onset: 2.0},
             {kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 8.0}]
  - name: open coil then lvdt bias at 5 s
    faults: [{kind: coil_break, lane: 3, onset: 2.0},
             {kind: sensor_bias, lane: 2, magnitude: 0.5, onset: 5.0}]
  - name: open coil then lvdt bias at 8 s
    faults: [{kind: coil_break, lane: 3, onset: 2.0},
             {kind: sensor_bias, lane: 2, magnitude: 0.5, onset: 8.0}]
  - name: lvdt bias then current sensor at 5 s
    faults: [{kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0},
             {kind: current_sensor, lane: 2, magnitude: 0.1, onset: 5.0}]
  - name: lvdt bias then current sensor at 8 s
    faults: [{kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0},
             {kind: current_sensor, lane: 2, magnitude: 0.1, onset: 8.0}]
  - name: lvdt bias then coil short at 3.5 s
    faults: [{kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0},
             {kind: coil_short, lane: 2, magnitude: 0.5, onset: 3.5}]
  - name: current sensor then coil voltage at 3.5 s
    faults: [{kind: current_sensor, lane: 3, magnitude: 0.1, onset: 2.0},
             {kind: coil_voltage, lane: 1, magnitude: 2.0, onset: 3.5}]
  - name: lvdt scale then friction at 3.5 s
    faults: [{kind: sensor_scale, lane: 2, magnitude: 0.1, onset: 2.0},
             {kind: valve_friction, magnitude: 3.0, onset: 3.5}]
  - name: coil short then lvdt bias at 3.5 s
    faults: [{kind: coil_short, lane: 2, magnitude: 0.5, onset: 2.0},
             {kind: sensor_bias, lane: 4, magnitude: 0.5, onset: 3.5}]
  - name: spool sensor then coil resistance at 3.5 s
    faults: [{kind: spool_sensor, lane: 3, magnitude: 5.0e-5, onset: 2.0},
             {kind: coil_resistance, lane: 4, magnitude: 0.8, onset: 3.5}]
  - name: friction then lvdt bias at 3.5 s
    faults: [{kind: valve_friction, magnitude: 3.0, onset: 2.0},
             {kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 3.5}]
  - name: open coil then lvdt bias at 3.5 s
    faults: [{kind: coil_break, lane: 3, onset: 2.0},
             {kind: sensor_bias, lane: 2, magnitude: 0.5, onset: 3.5}]
  - name: lvdt bias then current sensor at 3.5 s
    faults: [{kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0},
             {kind: current_sensor, lane: 2, magnitude: 0.1, onset: 3.5}]
