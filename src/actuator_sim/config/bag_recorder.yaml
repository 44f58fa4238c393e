# Parameters of bag_recorder (actuator_sim). Override with --ros-args -p name:=value or --params-file.
/**:
  ros__parameters:
    # Topics to record: the measurements (what fdi_analyze and replay_node need) and the ground
    # truth (what the scoring needs); add /parity/residuals etc. to keep a live run's outputs
    topics: ["/actuator/measurements", "/actuator/ground_truth"]
    output: ""  # Bag directory to create (must not exist); empty = bags/recording_<time>
    storage: mcap  # mcap (readable when killed: actuator_sim.mcap_salvage) or sqlite3
    # Subscription history (messages buffered before writing): 10 s of the 1 kHz measurements,
    # so a slow disk write does not drop frames [1, 1e7]
    depth: 10000
