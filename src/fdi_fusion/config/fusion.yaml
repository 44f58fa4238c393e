# Parameters of fusion_node (fdi_fusion). Override with --ros-args -p name:=value or --params-file.
/**:
  ros__parameters:
    scheme: "adaptive"  # Coupling scheme: none, comparison or adaptive (paper section 5)
    stale_after: 1.0  # Seconds without input after which a source is reported stale
    isolation_delay: 0.05  # Seconds a candidate must stay the best match before it is decided
    model_update_interval: 0.2  # Minimum seconds between two parity models (adaptive)
    ekf_reset_service: "/ekf_node/reset_ddv"  # Trigger service that restarts the DDV filter after a gating change
    parity_every: 1  # Use every N-th residual frame
    # as parity_node's: about 0.5 ms of CPU per executor wake-up against up to one period of latency
    # (graph_benchmark --batch-period fusion=...: 2 ms 0.39 core, 3 ms 0.30, 5 ms 0.24)
    batch_period: 0.003  # Residual frames are taken from the queue every this many seconds
    log_symptoms: false  # Log the set of active symptoms whenever it changes
