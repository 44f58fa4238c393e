"""The fusion stage's gating frames applied to a filter bank at their sample time (ROS-free).

One implementation for ekf_node and the offline pipeline (``fdi_fusion.pipeline``): a
/fdi/ekf_gating frame (sensor validity, parameter-update enable, DDV restart; see
:mod:`actuator_sim.stamped_commands`) takes effect right before the first sample stamped at or
after its stamp, so the filters see it at the same sample live and offline.
"""

from __future__ import annotations

from collections.abc import Sequence

from actuator_sim.channels import RESTART_DDV_CHANNEL
from actuator_sim.stamped_commands import Command, StampedQueue

from .filters import FilterBank


class GatingInput:
    def __init__(self, bank: FilterBank) -> None:
        self.bank = bank
        self.queue: StampedQueue[Command] = StampedQueue()
        self.applied = 0
        self.restarts = 0

    def receive(self, apply_ns: int, names: Sequence[str], values: Sequence[float]) -> bool:
        """Queue one gating frame; returns True when it is late (applied at the next sample)."""
        return self.queue.push(apply_ns, Command.of(apply_ns, names, values))

    def before_sample(self, stamp_ns: int) -> None:
        """Apply the frames due at the sample ``stamp_ns`` (call before feeding that sample)."""
        for c in self.queue.due(stamp_ns):
            self.bank.set_gating(c.names, c.values)
            self.applied += 1
            if dict(zip(c.names, c.values)).get(RESTART_DDV_CHANNEL, 0.0) >= 0.5 and "ddv" in self.bank.filters:
                self.bank.filters["ddv"].reset("sensor gated by the parity space")
                self.restarts += 1

    @property
    def late(self) -> int:
        return self.queue.late
