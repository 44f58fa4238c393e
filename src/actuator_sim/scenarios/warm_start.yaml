# The diagnosis started on a warm actuator (a second run after a short turnaround): healthy, every
# coil 16 % above its cold resistance (+40 K), coil 3 24 % (+61 K), as at the end of the 1 h soak.
# A false decision until 2026-12-17 (docs/evaluation.md "Start on a warm actuator"): the parity
# space started from the cold design and slewed its voltage correction at 2 %/s, and the mismatch's
# residuals decided `coil3 coil_resistance` (16.4 ohm, parity only) at 4.44 s, while the EKF had
# the resistances right within 0.1 s. The first model is now applied at once: no decision.
#   ros2_ws/run actuator_sim simulate --scenario src/actuator_sim/scenarios/warm_start.yaml --out /tmp/warm.bag
#   ros2_ws/run fdi_fusion fdi_analyze /tmp/warm.bag --no-plots
name: warm_start
duration: 30.0
rate: 1000
seed: 22
profile: {type: pilot, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}
parameters:
  ddv: {coil_resistance_1: 11.56, coil_resistance_2: 11.56, coil_resistance_3: 12.38, coil_resistance_4: 11.56}
