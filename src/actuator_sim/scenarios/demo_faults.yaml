# Default scenario of the main job: pilot-like demands with a quiet hold at the end, and one
# fault of each kind of diagnosis: an instrument fault the parity space isolates (LVDT 1 bias,
# 2-4 s), a plant fault both methods see (coil 2 short from 6 s) and one only the EKF can
# quantify (system 1 leakage x10, ramped from 9 s). Times in s, lengths in m, voltages in V.
name: demo_faults
duration: 20.0
rate: 1000
seed: 7
profile:
  - {type: pilot, duration: 16.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
  - {type: hold, duration: 4.0, value: 0.0}
faults:
  - {kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 2.0, duration: 2.0}   # LVDT 1 +0.5 V
  - {kind: coil_short, lane: 2, magnitude: 0.5, onset: 6.0}                   # coil 2 loses half its R
  - {kind: inner_leakage, lane: 1, magnitude: 10.0, onset: 9.0, ramp: 1.0}    # system 1 leak x10
