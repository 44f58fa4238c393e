# The committed sample bag bags/sample_faults (remake: see bags/README.md).
name: sample_faults
duration: 4.0
rate: 1000
seed: 3
profile:
  - {type: step, duration: 2.0, amplitude: 0.004, period: 1.0}
  - {type: pilot, duration: 2.0, amplitude: 0.006}
faults:
  - {kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 1.0, duration: 1.0}
  - {kind: coil_break, lane: 3, onset: 2.5}
