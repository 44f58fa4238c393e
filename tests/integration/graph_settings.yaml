# Non-default settings for the three diagnosis nodes: fusion_graph_test.sh starts the live nodes
# with this file (--ros-args --params-file) and analyses their recording with fdi_analyze
# --params-file, and tests/fdi_fusion/test_settings.py checks that every value reaches the
# offline pipeline: offline = live at these settings too, not only at the defaults.
/**:
  ros__parameters:
    use_sim_time: false  # a standard parameter no node of ours declares: ignored, as by rclpy
    sample_rate: 1000.0
ekf_node:
  ros__parameters:
    publish_rate: 25.0
    ddv.update_every: 4
parity_node:
  ros__parameters:
    threshold_scale: 1.2
    primary.forgetting: 0.985
    secondary.forgetting: 0.96
fusion_node:
  ros__parameters:
    decision.fusion.isolation_delay: 0.08
    decision:  # nested, as a ROS 2 parameter file may write it
      evidence:
        coil_high: 1.25
      fusion:
        ekf_warmup:
          cyl1: 2.5
    coupling_delay: 0.3
    ekf_join: 0.07
