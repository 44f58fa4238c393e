"""The project's one ROS layer: everything the nodes of the four packages share about ROS.

- :mod:`.main` — a node's process life cycle (init, spin, clean stop on SIGINT/SIGTERM, the
  drain of queued messages, the teardown watchdog, exit codes), the ``/diagnostics`` helpers and
  named-channel frame messages;
- :mod:`.params` — parameters declared with descriptors and ranges from the package's config
  YAML, unknown names refused; :mod:`.args` — the command-line checks rclpy leaves to tracebacks;
- :mod:`.qos` — the QoS of the topic contract and the history depths, in one place;
- :mod:`.intake_thread` — a node's data subscriptions taken on a thread of their own, in batches;
- :mod:`.exit_watchdog` — the native timer that ends a process whose middleware teardown hangs.

The topic names and channel names are :mod:`actuator_sim.channels`; the ROS-free frame codec
is :mod:`actuator_sim.frame_codec` and the validated intake :mod:`actuator_sim.validated_intake`
(both shared by the nodes and the offline tools). The ``/fdi/decisions`` codec is
:mod:`fdi_fusion.decision_codec` (it encodes that package's decisions) and the decision stage's
input contract :mod:`fdi_fusion.input_check`.
"""
