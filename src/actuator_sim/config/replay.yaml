# Parameters of replay_node (actuator_sim). Override with --ros-args -p name:=value or --params-file.
/**:
  ros__parameters:
    bag: ""  # Bag directory to replay (rosbag2, MCAP or sqlite3); required
    rate: 1.0  # 1 = original timing, N = N times faster, 0 = as fast as possible [0, 1000]
    start: 0.0  # Start of the replayed window (s from the bag's first message) [0, 1e+07]
    end: 0.0  # End of the window (s from the bag's first message); 0 = the end of the bag [0, 1e+07]
    publish_clock: true  # Publish /clock from the measurement stamps
    ground_truth: true  # Also replay /actuator/ground_truth when the bag has it
    qos_depth: 5000  # History of the measurement publisher (transient local) [1, 100000]
    wait_for_subscribers: 0  # Start only when this many subscribers match the measurements [0, 1000]
