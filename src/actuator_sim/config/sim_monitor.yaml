# Parameters of sim_monitor (actuator_sim). Override with --ros-args -p name:=value or --params-file.
/**:
  ros__parameters:
    period: 1.0  # Seconds (sim time) between status lines: one line a second reads well [0.01, 3600]
    show_parity: true  # Print the parity residuals' alarms as they change
    # Seconds (sim time) a residual stays listed after its last alarm: an alarm that flickers
    # at 1 kHz would otherwise print a line per sample [0, 60]
    alarm_hold: 0.5
    exit_after_idle: 0.0  # Exit after this many seconds without measurements (0 = never) [0, 3600]
