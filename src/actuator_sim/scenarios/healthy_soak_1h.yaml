# One hour of healthy operation over every profile kind (pilot of several bandwidths, holds off
# centre, sines, 2-8 mm steps of 0.5-3 s, sweeps to 10 Hz), with coil heating: all four coils warm
# by 40 K over the first half hour, then coil 3 alone by 25 K more. A diagnosis must decide nothing
# here; sized for issue 12's "false decisions per hour" (docs/evaluation.md, "Long healthy operation"):
#   ros2_ws/run actuator_sim simulate --scenario src/actuator_sim/scenarios/healthy_soak_1h.yaml --out /tmp/soak1h.bag
#   ros2_ws/run fdi_fusion fdi_analyze /tmp/soak1h.bag --no-plots
name: healthy_soak_1h
duration: 3600.0
rate: 1000
seed: 22
profile:
- {type: pilot, duration: 300.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
- {type: step, duration: 120.0, amplitude: 0.005, period: 2.0}
- {type: hold, duration: 60.0, value: 0.0}
- {type: sweep, duration: 120.0, amplitude: 0.002, f0: 0.2, f1: 10.0}
- {type: sine, duration: 120.0, amplitude: 0.005, frequency: 1.0}
- {type: step, duration: 180.0, amplitude: 0.002, period: 1.0}
- {type: pilot, duration: 300.0, amplitude: 0.004, bandwidth: 3.0, mean_interval: 0.3}
- {type: step, duration: 120.0, amplitude: 0.008, period: 3.0}
- {type: sweep, duration: 180.0, amplitude: 0.003, f0: 1.0, f1: 10.0}
- {type: hold, duration: 120.0, value: 0.002}
- {type: pilot, duration: 180.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
- {type: pilot, duration: 600.0, amplitude: 0.006, bandwidth: 1.0, mean_interval: 1.0}
- {type: sine, duration: 180.0, amplitude: 0.002, frequency: 5.0}
- {type: step, duration: 240.0, amplitude: 0.005, period: 2.0}
- {type: pilot, duration: 180.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
- {type: sweep, duration: 300.0, amplitude: 0.002, f0: 0.2, f1: 10.0}
- {type: hold, duration: 60.0, value: -0.002}
- {type: step, duration: 120.0, amplitude: 0.003, period: 0.5}
- {type: pilot, duration: 120.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
drifts:
- kind: coil_temperature
  delta_kelvin: 40
  onset: 0
  duration: 1800
  coils: [1, 2, 3, 4]
- kind: coil_temperature
  delta_kelvin: 25
  onset: 1800
  duration: 1800
  coils: [3]
