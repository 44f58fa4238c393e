# Parameters of fusion_node (fdi_fusion). Override with --ros-args -p name:=value or --params-file.
# The decision numbers (bands, confirmation times, isolation delays, warm-ups) are parameters
# decision.<section>.<name> whose defaults and their reasons are in config/decision.yaml: set
# them here, in a --params-file or with -p decision.fusion.isolation_delay:=0.08.
/**:
  ros__parameters:
    scheme: "adaptive"  # Coupling scheme: none, comparison or adaptive (paper section 5)
    stale_after: 1.0  # Seconds without input after which a source is reported stale
    model_update_interval: 0.2  # Minimum seconds between two parity models (adaptive)
    # the coupling outputs (gating, DDV restart, parity model) take effect this long after the
    # sample they were computed at, in ekf_node and parity_node as in the offline pipeline. It must
    # exceed the graph's lag: ekf_join + the residual path (p99 3 ms) + one ekf_node batch
    # (10 ms), some 65 ms in all, + a margin. A late frame is applied at the next sample, logged
    # and counted (late_gating, late_models in /diagnostics): in fusion_graph_test's runs a first
    # frame came 9-288 ms late in 1-3 of a run's 13 cases (start-up), until the coupling horizon
    # (/fdi/coupling_horizon: the nodes hold their samples past it), which needs the delay to
    # exceed ekf_join + 0.1 s (else no horizon is sent: coupling.HORIZON_MARGIN). A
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
    # EKF frames wait at most this long (wall) for the residual stream (parity_node stopped), then
    # flow without it and the EKF alone decides once the parity space is stale (stale_after). Longer
    # than reorder_wait: a held EKF frame only delays, while a flow started during a mere stall of
    # parity_node orders the frames unlike the offline pipeline would
    parity_wait: 2.0
    parity_every: 1  # Use every N-th residual frame
    # as parity_node's: the data flow's thread wakes at most every batch_period (some 30 us of CPU
    # per wake-up, actuator_sim.ros.intake_thread) against up to one period of latency. Measured with
    # parity at the same value (graph_benchmark --batch-period parity=S --batch-period fusion=S,
    # 2026-12-16): 3 ms fusion 0.10 core, parity-path p99 6.6 ms; 1 ms 0.15 core, p99 3.0 ms;
    # 0.5 ms 0.19 core, p99 3.1 ms. 1 ms: the latency target (p99 <= 5 ms) with margin
    batch_period: 0.001  # The data flow takes its queued frames at most every this many seconds
    # fusion_node announces /fdi/decisions only once its inputs (estimates, residuals) and outputs
    # (gating, parity model) have matched their nodes: a simulator that waits for the decisions
    # topic (sim_node wait_for_topics) then starts on a wired loop. DDS completes the matches of
    # processes started together up to some 0.5 s after the topics appear (fusion_graph_test, before
    # this: the first coupling frames 42-387 ms late in 0-6 of 13 cases). Alone (no ekf_node,
    # say) the decisions still come, this long after start
    wired_timeout: 10.0
    log_symptoms: false  # Log the set of active symptoms whenever it changes
