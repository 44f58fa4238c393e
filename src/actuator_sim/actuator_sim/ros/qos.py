"""The QoS of the project's topics (README "Topic contract"), in one place.

Every sample stream and every coupling topic is reliable and transient local: a subscriber that
joins late — or whose DDS match completes after the publisher started, which took up to 0.8 s on
this machine — still gets the publisher's recent history, in order, as the offline pipeline
sees the whole recording. Volatile subscribers stay compatible (they get no history).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

STREAM_HISTORY = 5000  # frames of the 1 kHz streams (measurements, residuals): 5 s
ESTIMATE_HISTORY = 250  # frames of ekf_node's 50 Hz estimate topics: 5 s
GROUND_TRUTH_HISTORY = 1000  # frames of /actuator/ground_truth (100 Hz): 10 s
STATISTICS_HISTORY = 250  # frames of /parity/statistics (50 Hz): 5 s
# frames of the coupling commands (/fdi/ekf_gating, /fdi/parity_model; at most one per 50 Hz EKF
# frame): 5 s. Each is an event stamped with the sample it takes effect at, not a state: with a
# history of 1 a gating frame that carried restart.ddv = 1 was overwritten by the next one 20 ms
# later whenever ekf_node took it later than that, and the DDV filter never restarted (a
# fresh-clone --busy run at c55e705: fusion_node logged the restart at 3.239 s, ekf_node none;
# the restarted-in-fusion, not-restarted-in-ekf_node filter then decided a false valve damping)
COMMAND_HISTORY = 250


def latched(depth: int = 1) -> QoSProfile:
    """Reliable, transient local, keep last ``depth``: a subscriber that joins late gets the last
    ``depth`` frames (depth 1, the coupling and decision topics: the current state)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def commands() -> QoSProfile:
    """The coupling commands' topics: latched, every command of the last 5 s (COMMAND_HISTORY)."""
    return latched(COMMAND_HISTORY)


def stream(depth: int = STREAM_HISTORY) -> QoSProfile:
    """A 1 kHz stream (``/actuator/measurements``, ``/parity/residuals``): latched, 5 s of history."""
    return latched(depth)


def reliable(depth: int, transient_local: bool = False) -> QoSProfile:
    """Reliable, keep last ``depth``; volatile unless ``transient_local`` (monitors, the recorder)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if transient_local else DurabilityPolicy.VOLATILE)
