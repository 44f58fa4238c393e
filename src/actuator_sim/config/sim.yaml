# Parameters of sim_node (actuator_sim). Ranges and descriptions: README 'sim_node parameters'
# or the node's descriptors. Override with --ros-args -p name:=value or --params-file.
/**:
  ros__parameters:
    scenario: ""  # Scenario YAML file (set at run time: a new run from t = 0)
    hold: false  # Produce no sample while true (changeable at run time)
    rate: 1000.0  # Output sample rate (Hz) [10, 20000]
    seed: 0  # Noise and pilot-demand seed (when no scenario file) [0, 2.14748e+09]
    substeps: 2  # Integrator steps per sample (ROS2 Rosenbrock) [1, 50]
    profile: "pilot"  # Demand profile when no scenario file {hold, step, sine, sweep, pilot, topic}
    profile_amplitude: 0.008  # Demand amplitude (m) of the built-in profile [0, 0.022]
    duration: 0.0  # Stop after this sim time (s) [0, 1e+07]
    exit_at_end: true  # Exit (code 0) when the duration is reached
    real_time_factor: 1.0  # 1 = real time, N = N times faster, 0 = as fast as possible [0, 1000]
    publish_clock: false  # Publish /clock and stamp with sim time (implied by factor != 1)
    ground_truth_rate: 100.0  # Rate of /actuator/ground_truth (Hz), 0 = off [0, 20000]
    diagnostics_rate: 1.0  # Rate of /diagnostics (Hz) [0.1, 100]
    qos_depth: 5000  # History of the measurement publisher (transient local) [1, 100000]
    publish_batch: 2  # Samples produced per wake-up (stamps stay exact; adds (batch-1)/rate latency) [1, 1000]
    wait_for_subscribers: 0  # Start only when this many subscribers match the measurements [0, 1000]
    wait_for_topics: [""]  # Start only when each of these topics has a publisher and a subscriber
    fault_ramp: 0.0  # Ramp time (s) of faults set at run time [0, 3600]
    fault.sensor_bias.lane1: 0.0  # spool position sensor bias: S_bj += magnitude [V] [-10, 10]
    fault.sensor_bias.lane2: 0.0  # spool position sensor bias: S_bj += magnitude [V] [-10, 10]
    fault.sensor_bias.lane3: 0.0  # spool position sensor bias: S_bj += magnitude [V] [-10, 10]
    fault.sensor_bias.lane4: 0.0  # spool position sensor bias: S_bj += magnitude [V] [-10, 10]
    fault.sensor_scale.lane1: 0.0  # spool position sensor scale factor: Skf_j *= 1 + magnitude [1] [-0.9, 2]
    fault.sensor_scale.lane2: 0.0  # spool position sensor scale factor: Skf_j *= 1 + magnitude [1] [-0.9, 2]
    fault.sensor_scale.lane3: 0.0  # spool position sensor scale factor: Skf_j *= 1 + magnitude [1] [-0.9, 2]
    fault.sensor_scale.lane4: 0.0  # spool position sensor scale factor: Skf_j *= 1 + magnitude [1] [-0.9, 2]
    fault.sensor_hard.lane1: "none"  # spool position sensor hard fault: output stuck at magnitude (0, +10 or -10 V) {none, 0V, +10V, -10V}
    fault.sensor_hard.lane2: "none"  # spool position sensor hard fault: output stuck at magnitude (0, +10 or -10 V) {none, 0V, +10V, -10V}
    fault.sensor_hard.lane3: "none"  # spool position sensor hard fault: output stuck at magnitude (0, +10 or -10 V) {none, 0V, +10V, -10V}
    fault.sensor_hard.lane4: "none"  # spool position sensor hard fault: output stuck at magnitude (0, +10 or -10 V) {none, 0V, +10V, -10V}
    fault.coil_short.coil1: 0.0  # force-motor coil short (shorted turns): R_Cj *= 1 - magnitude [1] [0, 0.95]
    fault.coil_short.coil2: 0.0  # force-motor coil short (shorted turns): R_Cj *= 1 - magnitude [1] [0, 0.95]
    fault.coil_short.coil3: 0.0  # force-motor coil short (shorted turns): R_Cj *= 1 - magnitude [1] [0, 0.95]
    fault.coil_short.coil4: 0.0  # force-motor coil short (shorted turns): R_Cj *= 1 - magnitude [1] [0, 0.95]
    fault.coil_break.coil1: false  # force-motor coil break: R_Cj = 1e+06 ohm (open circuit) when magnitude > 0
    fault.coil_break.coil2: false  # force-motor coil break: R_Cj = 1e+06 ohm (open circuit) when magnitude > 0
    fault.coil_break.coil3: false  # force-motor coil break: R_Cj = 1e+06 ohm (open circuit) when magnitude > 0
    fault.coil_break.coil4: false  # force-motor coil break: R_Cj = 1e+06 ohm (open circuit) when magnitude > 0
    fault.valve_friction: 1.0  # increased valve (spool) friction: F_C *= magnitude [1] [0, 100]
    fault.inner_leakage.system1: 1.0  # internal tandem-cylinder leakage of one system: K_Li *= magnitude [1] [0, 10000]
    fault.inner_leakage.system2: 1.0  # internal tandem-cylinder leakage of one system: K_Li *= magnitude [1] [0, 10000]
    fault.edge_wear.system1: 0.0  # valve edge wear of one system's metering edges: overlaps y01..y04 -= magnitude [m] [0, 0.0001]
    fault.edge_wear.system2: 0.0  # valve edge wear of one system's metering edges: overlaps y01..y04 -= magnitude [m] [0, 0.0001]
    fault.coil_voltage.coil1: 0.0  # additive coil voltage fault f_u (actuator fault): applied U_j = commanded U_j + magnitude  [-28, 28]
    fault.coil_voltage.coil2: 0.0  # additive coil voltage fault f_u (actuator fault): applied U_j = commanded U_j + magnitude  [-28, 28]
    fault.coil_voltage.coil3: 0.0  # additive coil voltage fault f_u (actuator fault): applied U_j = commanded U_j + magnitude  [-28, 28]
    fault.coil_voltage.coil4: 0.0  # additive coil voltage fault f_u (actuator fault): applied U_j = commanded U_j + magnitude  [-28, 28]
    fault.current_sensor.coil1: 0.0  # additive coil current sensor fault f_yi: measured i_j += magnitude [A] [-5, 5]
    fault.current_sensor.coil2: 0.0  # additive coil current sensor fault f_yi: measured i_j += magnitude [A] [-5, 5]
    fault.current_sensor.coil3: 0.0  # additive coil current sensor fault f_yi: measured i_j += magnitude [A] [-5, 5]
    fault.current_sensor.coil4: 0.0  # additive coil current sensor fault f_yi: measured i_j += magnitude [A] [-5, 5]
    fault.spool_sensor.lane1: 0.0  # additive spool position sensor fault f_yx: yS_j += Skf_j * magnitude [m] [-0.002, 0.002]
    fault.spool_sensor.lane2: 0.0  # additive spool position sensor fault f_yx: yS_j += Skf_j * magnitude [m] [-0.002, 0.002]
    fault.spool_sensor.lane3: 0.0  # additive spool position sensor fault f_yx: yS_j += Skf_j * magnitude [m] [-0.002, 0.002]
    fault.spool_sensor.lane4: 0.0  # additive spool position sensor fault f_yx: yS_j += Skf_j * magnitude [m] [-0.002, 0.002]
    fault.coil_resistance.coil1: 0.0  # coil resistance fault f_R: R_Cj *= 1 + magnitude (lane 0: all coils, the paper's equivalen [-0.9, 10]
    fault.coil_resistance.coil2: 0.0  # coil resistance fault f_R: R_Cj *= 1 + magnitude (lane 0: all coils, the paper's equivalen [-0.9, 10]
    fault.coil_resistance.coil3: 0.0  # coil resistance fault f_R: R_Cj *= 1 + magnitude (lane 0: all coils, the paper's equivalen [-0.9, 10]
    fault.coil_resistance.coil4: 0.0  # coil resistance fault f_R: R_Cj *= 1 + magnitude (lane 0: all coils, the paper's equivalen [-0.9, 10]
    fault.damping: 0.0  # mechanical damping fault f_d: D_vis *= 1 + magnitude [1] [-1, 100]
