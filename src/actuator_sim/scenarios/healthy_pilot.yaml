# Healthy operation: pilot-like demands, no faults (false-alarm runs).
name: healthy_pilot
duration: 60.0
rate: 1000
seed: 11
profile: {type: pilot, amplitude: 0.01, bandwidth: 2.0, mean_interval: 0.6}
