# Soak suite (issue 14): over an hour of healthy operation across every profile kind, with coil
# heating, and faults injected late in long runs — a diagnosis must stay quiet for hours and
# still decide a fault that comes after them. Run on the engine (a local cluster by default, or
# --scheduler tcp://host:8786):
#   ros2_ws/run fdi_fusion fdi_evaluate src/fdi_fusion/suites/soak.yaml
# Healthy: 3 profiles (every kind in one mixed demand; fast steps alone; pilot-like demands) x
# 2 drifts (all coils +40 K; coil 3 alone +40 K, uneven heating) x 1 seed, 600 s each: 1 h.
# Faults: four kinds (an instrument fault the parity space isolates, a coil fault both methods
# see, a current-sensor fault, a plant fault only the EKF quantifies) at 540 s of 600 s runs on
# the mixed profile: 40 min more, 9 of them before the onsets. Not in CI (some 12 min on two
# cores); tests/fdi_fusion/test_engine.py runs a 2-minute slice of it.
name: soak
duration: 600.0
onset: 540.0
seeds: [11]
scheme: adaptive
profiles:
  mixed:
    - {type: pilot, duration: 120.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
    - {type: step, duration: 60.0, amplitude: 0.005, period: 2.0}
    - {type: hold, duration: 30.0, value: 0.002}
    - {type: sweep, duration: 90.0, amplitude: 0.002, f0: 0.2, f1: 10.0}
    - {type: sine, duration: 60.0, amplitude: 0.005, frequency: 1.0}
    - {type: step, duration: 60.0, amplitude: 0.003, period: 0.5}
    - {type: pilot, duration: 180.0, amplitude: 0.004, bandwidth: 3.0, mean_interval: 0.3}
  steps: {type: step, amplitude: 0.005, period: 1.0}
  pilot: {type: pilot, amplitude: 0.01}
faults:
  - {kind: sensor_bias, lanes: [1], magnitudes: [0.5], profiles: [mixed]}
  - {kind: coil_short, lanes: [2], magnitudes: [0.5], profiles: [mixed]}
  - {kind: current_sensor, lanes: [3], magnitudes: [0.1], profiles: [mixed]}
  - {kind: inner_leakage, lanes: [1], magnitudes: [20.0], profiles: [mixed]}
healthy:
  duration: 600.0
  drifts:
    uniform: [{kind: coil_temperature, delta_kelvin: 40, onset: 0, duration: 600, coils: [1, 2, 3, 4]}]
    coil_3: [{kind: coil_temperature, delta_kelvin: 40, onset: 0, duration: 300, coils: [3]}]
thresholds:
  false_alarms_per_hour: 0.0
