# Parameters of parity_node (actuator_parity). Override with --ros-args -p name:=value or
# --params-file. Alarm limits live in parity_thresholds.yaml (parity_report calibrate).
/**:
  ros__parameters:
    families: ["primary", "secondary", "nonlinear", "set_of_models"]  # Residual families to run
    sample_rate: 1000.0  # Nominal measurement rate (Hz)
    # the data flow's thread wakes at most every batch_period (some 30 us of CPU per wake-up against
    # 0.45 ms for an executor timer: actuator_sim.ros.intake_thread). With fusion at the same value
    # (graph_benchmark, 2026-12-16): 3 ms parity 0.13 core, parity-path p99 6.6 ms; 1 ms 0.17 core,
    # p99 3.0 ms; 0.5 ms 0.21 core, p99 3.1 ms
    batch_period: 0.001  # The data flow takes its queued measurements at most every this many seconds
    # 0.8 s: the longest start-up lag of fusion_node the fusion graph test logged was the 0.2 s
    # coupling delay + 0.39 s, and under fusion_node's stale_after (1 s): a lagging fusion_node
    # that holds this node back does not call it stale for that (actuator_sim.coupling_horizon)
    horizon_wait: 0.8  # Seconds (wall time) a sample may wait for fusion_node's coupling horizon (its commands for that sample all sent) before the node goes on without it (0 = never wait)
    publish_every: 1  # Publish the residual frame of every N-th sample
    # /parity/statistics (raw residuals, means, variances; changeable at run time): 20 = 50 Hz,
    # the rate of the EKF estimates. The means and variances of forgetting 0.99 move on a 0.1 s
    # time scale, which 50 Hz shows; the alarms they raise are in every residual frame. 0 = never
    statistics_every: 20
    thresholds_file: ""  # '' = config/parity_thresholds.yaml of this package
    threshold_scale: 1.0  # Factor on every alarm limit (changeable at run time)
    primary.forgetting: 0.99  # Forgetting factors of the recursive mean and variance
    secondary.forgetting: 0.95
    nonlinear.forgetting: 0.99
    set_of_models.forgetting: 0.99
    # the statistics hold through a fast transient (a coil voltage jump > 2 V, the LVDTs' median
    # faster than 0.02 m/s: actuator_sim.ddv's rule) and this many parity windows after it: the
    # linear relations do not hold there (healthy 5 mm steps: residuals of 600 alarm limits, every
    # symptom confirmed without it; 1 window left 1.08 limits under 3 mm steps, 2 windows 0.85)
    transient_hold: 2.0
    design.primary_order: 4  # Window order s of the equivalent-coil relations (s + 1 samples)
    design.set_order: 3  # Window order s of the set-of-models relations
    redesign_threshold: 0.05  # Relative change of the coils' mean resistance in /fdi/parity_model beyond which the node re-designs (for the mean; each lane's difference and anything below it are corrected in the coil voltages; 0 = every model) [0, 1]
    redesign_min_interval: 5.0  # Minimum sample time between the starts of two re-designs from /fdi/parity_model (s)
    # a re-design is installed this long (sample time) after its start, live and offline alike: a
    # design takes 0.45 s of CPU on an idle core and took up to 7 s beside a busy graph on two cores
    # (a design not ready in time is installed when ready and counted as late_designs)
    redesign_delay: 5.0
    # a re-design runs beside the installed design for this many time constants 1/(1 - forgetting)
    # of the slowest statistic (0.5 s at 0.99), then takes over with its own window and statistics:
    # exp(-5) = 0.7 % of its start left. The hold it replaced spliced the old statistics onto the
    # new residuals (a re-design to the same design: up to 1.75 alarm limits in a healthy minute)
    redesign_warmup: 5.0
