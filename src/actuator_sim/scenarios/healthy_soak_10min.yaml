# Ten minutes of healthy operation over every profile kind, with uneven coil heating (coils 1
# and 2 warm by 30 K, 3 and 4 stay cold): a diagnosis must decide nothing here. The baseline of
# issue 12 (docs/evaluation.md, "Long healthy operation"):
#   ros2_ws/run actuator_sim simulate --scenario src/actuator_sim/scenarios/healthy_soak_10min.yaml --out /tmp/soak.bag
#   ros2_ws/run fdi_fusion fdi_analyze /tmp/soak.bag --no-plots
name: healthy_soak_10min
duration: 600.0
rate: 1000
seed: 21
profile:
  - {type: pilot, duration: 120.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
  - {type: hold, duration: 60.0, value: 0.0}
  - {type: sine, duration: 60.0, amplitude: 0.005, frequency: 1.0}
  - {type: step, duration: 120.0, amplitude: 0.005, period: 2.0}
  - {type: sweep, duration: 60.0, amplitude: 0.002, f0: 0.2, f1: 10.0}
  - {type: pilot, duration: 180.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
drifts:
  - {kind: coil_temperature, delta_kelvin: 30, onset: 0, duration: 600, coils: [1, 2]}
