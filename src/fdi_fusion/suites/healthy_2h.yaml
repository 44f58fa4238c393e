# Two hours of healthy operation with coil heating, every profile kind (issue 12, item 5: the
# healthy section sized for hours, not minutes). 12 runs of 600 s: two profiles (every kind in
# one mixed demand; fast steps alone, the hardest for the filters) x two drifts (all coils +40 K;
# coil 3 alone +40 K, uneven heating) x three seeds. A diagnosis must decide nothing here:
#   ros2_ws/run fdi_fusion fdi_evaluate src/fdi_fusion/suites/healthy_2h.yaml
name: healthy_2h
seeds: [1, 2, 3]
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
faults: []
healthy:
  duration: 600.0
  drifts:
    uniform: [{kind: coil_temperature, delta_kelvin: 40, onset: 0, duration: 600, coils: [1, 2, 3, 4]}]
    coil_3: [{kind: coil_temperature, delta_kelvin: 40, onset: 0, duration: 300, coils: [3]}]
thresholds:
  false_alarms_per_hour: 0.0
