# Parameters of fusion_node (fdi_fusion). Override with --ros-args -p name:=value or --params-file.
/**:
  ros__parameters:
    scheme: "adaptive"  # Coupling scheme: none, comparison or adaptive (paper section 5)
    stale_after: 1.0  # Seconds without input after which a source is reported stale
    isolation_delay: 0.05  # Seconds a candidate must stay the best match before it is decided
    model_update_interval: 0.2  # Minimum seconds between two parity models (adaptive)
    # the coupling outputs (gating, DDV restart, parity model) take effect this long after the
    # sample they were computed at, in ekf_node and parity_node as in the offline pipeline. It must
    # exceed the graph's lag: ekf_join + the residual path (p99 6-9 ms) + one ekf_node batch
    # (10 ms), some 65 ms in all, + a margin. A late frame is applied at the next sample, logged
    # and counted (late_gating, late_models in /diagnostics): in fusion_graph_test's runs (its
    # log names each) a first frame came 42-387 ms late in 0-6 of a run's 13 cases (start-up). A
    # longer delay also delays the excitation gating of the parameter updates: with 0.5 or 1.0 s
    # an edge wear 0.5 s into a 4 s run was no longer decided within the run
    # (tests/fdi_fusion/test_event_driven.py; the CI suite's longer runs decide the same at 0.2
    # and 1.0 s: fdi_evaluate src/fdi_fusion/suites/ci.yaml --params-file FILE).
    coupling_delay: 0.2
    # an EKF frame joins the residual stream this long after its stamp: ekf_node takes samples in
    # 10 ms batches, so its frames reach the fusion 10-20 ms after the residual frames of the same
    # sample; with 50 ms no residual frame waits for them unless the EKF lags more than that
    ekf_join: 0.05
    # a residual frame waits at most this long (wall) for an EKF frame that is due (ekf_node stopped)
    reorder_wait: 0.5
    parity_every: 1  # Use every N-th residual frame
    # as parity_node's: about 0.5 ms of CPU per executor wake-up against up to one period of latency
    # (graph_benchmark --batch-period fusion=...: 2 ms 0.39 core, 3 ms 0.30, 5 ms 0.24)
    batch_period: 0.003  # Residual frames are taken from the queue every this many seconds
    log_symptoms: false  # Log the set of active symptoms whenever it changes
