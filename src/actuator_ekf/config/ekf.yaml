# Parameters of ekf_node (actuator_ekf). Tuning in physical units; arrays follow the state
# order of docs/ekf.md. Override with --ros-args -p name:=value or --params-file.
/**:
  ros__parameters:
    filters: ["ddv", "cyl1", "cyl2"]  # Filters to run (ddv, cyl1, cyl2)
    sample_rate: 1000.0  # Nominal measurement rate (Hz)
    publish_rate: 50.0  # Rate of the estimate topics (Hz)
    # 10 ms: the estimates are due every 20 ms and the fusion stage waits for one only 50 ms after
    # its stamp (ekf_join), so a shorter period would buy nothing but wake-ups
    batch_period: 0.01  # The data flow takes its queued measurements at most every this many seconds
    # 0.8 s: the longest start-up lag of fusion_node the fusion graph test logged was the 0.2 s
    # coupling delay + 0.39 s, and under fusion_node's stale_after (1 s): a lagging fusion_node
    # that holds this node back does not call it stale for that (actuator_sim.coupling_horizon)
    horizon_wait: 0.8  # Seconds (wall time) a sample may wait for fusion_node's coupling horizon (its commands for that sample all sent) before the node goes on without it (0 = never wait)
    ddv.process_sd: [0.0002, 0.0002, 0.0002, 0.0002, 0.0002, 0.05, 1.0e-06]  # Process noise sd per dynamic state (per sqrt(s))
    ddv.parameter_sd: [0.05, 0.05, 0.05, 0.05, 0.2, 2.0, 0.002, 0.002, 0.002, 0.002, 5.0, 5.0, 5.0, 5.0]  # Random-walk sd per parameter (per sqrt(s)), eq. 7
    ddv.measurement_sd: [0.001, 0.001, 0.001, 0.001, 0.005, 0.005, 0.005, 0.005]  # Measurement noise sd per output
    ddv.initial_sd: [0.001, 0.001, 0.001, 0.001, 0.001, 0.01, 2.0e-05, 1.0, 1.0, 1.0, 1.0, 2.0, 20.0, 0.1, 0.1, 0.1, 0.1, 500.0, 500.0, 500.0, 500.0]  # Initial sd per state (P0)
    ddv.t_para: 30.0  # T_para of eq. 8-9 (s): how long missing excitation is tolerated
    ddv.update_every: 1  # Covariance step and measurement update every N samples (state: every sample)
    ddv.transient_hold: 0.0  # DDV parameter updates pause this long (s) after a fast transient: a coil voltage jumping by more than 2 V between samples, the spool faster than 0.02 m/s (0 = never: the default since the filter integrates such samples as finely as the simulator, docs/ekf.md)
    cylinder.process_sd: [200000.0, 200000.0]  # Process noise sd per dynamic state (per sqrt(s))
    cylinder.parameter_sd: [3.0e-13, 0.0001, 1.0e+06, 1.0e-07, 1.0e-07, 1.0e-07, 1.0e-07]  # Random-walk sd per parameter (per sqrt(s)), eq. 7
    cylinder.measurement_sd: [20000.0, 20000.0]  # Measurement noise sd per output
    cylinder.initial_sd: [50000.0, 50000.0, 1.0e-13, 0.003, 3.0e+08, 1.0e-05, 1.0e-05, 1.0e-05, 1.0e-05]  # Initial sd per state (P0)
    cylinder.t_para: 30.0  # T_para of eq. 8-9 (s): how long missing excitation is tolerated
    cylinder.update_every: 2  # Covariance step and measurement update every N samples (state: every sample)
    # 50 ms: the DDV filter re-run on the thinned streams of four restarted ekf_nodes (a starved
    # late joiner reading every second or third sample) kept D_vis at 19.2-26.1 N*s/m (nominal
    # 20) with it, fell to 6.4 with 10 ms and ran to 0-881 without a pause (docs/ekf.md, "Gaps")
    gap_hold: 0.05  # Every filter's parameter updates pause this long (s) from a sample that came over a gap in the measurements (the inputs held across it are not the plant's; 0 = never)
