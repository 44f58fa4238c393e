"""When the EKF publishes its estimate frames: one per publish period of *sample* time (ROS-free).

One implementation for ekf_node and the offline pipeline, so that both emit estimate frames at
the same samples: the first after the last sample of the first period (the 20th at 1 kHz and
50 Hz), then every period; the schedule restarts after a gap of more than ten periods. Sample
time makes it right for a replay faster than real time and independent of how the samples were
batched.
"""

from __future__ import annotations


class EstimateSchedule:
    def __init__(self, publish_rate: float, sample_rate: float) -> None:
        """Rates in Hz (publish_rate of the estimate frames, sample_rate of the measurements)."""
        if not (publish_rate > 0 and sample_rate > 0):
            raise ValueError(f"rates must be > 0 Hz, got publish {publish_rate}, sample {sample_rate}")
        self.period_ns = round(1e9 / publish_rate)
        self.sample_ns = round(1e9 / sample_rate)
        self.due_ns: int | None = None

    def due(self, stamp_ns: int) -> bool:
        """Call after each sample the filters used (``stamp_ns``: its stamp): True when the
        estimate frames are due now."""
        if self.due_ns is None or stamp_ns - self.due_ns > 10 * self.period_ns:
            self.due_ns = stamp_ns + self.period_ns - self.sample_ns
        if stamp_ns >= self.due_ns:
            self.due_ns += self.period_ns
            return True
        return False
