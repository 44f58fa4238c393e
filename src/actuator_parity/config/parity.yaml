# Parameters of parity_node (actuator_parity). Override with --ros-args -p name:=value or
# --params-file. Alarm limits live in parity_thresholds.yaml (parity_report calibrate).
/**:
  ros__parameters:
    families: ["primary", "secondary", "nonlinear", "set_of_models"]  # Residual families to run
    sample_rate: 1000.0  # Nominal measurement rate (Hz)
    # every wake-up of rclpy's executor costs about 0.5 ms of CPU here: 3 ms keeps the node near
    # 0.25 core with 1-2 ms of added latency (graph_benchmark --batch-period parity=...: 2 ms 0.32
    # core, 3 ms 0.24, 4 ms 0.20)
    batch_period: 0.003  # Measurements are taken from the queue every this many seconds
    publish_every: 1  # Publish the residual frame of every N-th sample
    thresholds_file: ""  # '' = config/parity_thresholds.yaml of this package
    threshold_scale: 1.0  # Factor on every alarm limit (changeable at run time)
    primary.forgetting: 0.99  # Forgetting factors of the recursive mean and variance
    secondary.forgetting: 0.95
    nonlinear.forgetting: 0.99
    set_of_models.forgetting: 0.99
    design.primary_order: 4  # Window order s of the equivalent-coil relations (s + 1 samples)
    design.set_order: 3  # Window order s of the set-of-models relations
    redesign_threshold: 0.05  # Relative coil-resistance change in /fdi/parity_model beyond which the node re-designs (below it the coil voltages are corrected; 0 = every model) [0, 1]
    redesign_min_interval: 5.0  # Minimum sample time between the starts of two re-designs from /fdi/parity_model (s)
    # a re-design is installed this long (sample time) after its start, live and offline alike: a
    # design takes 0.45 s of CPU on an idle core and took up to 7 s beside a busy graph on two cores
    # (a design not ready in time is installed when ready and counted as late_designs)
    redesign_delay: 5.0
