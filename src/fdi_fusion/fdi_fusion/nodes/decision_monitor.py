"""decision_monitor: the fault decisions in a terminal, one line each time one changes.

Subscribes ``/fdi/decisions`` (transient local: a monitor started late sees the current state)
and prints, per component whose level, class or magnitude changes, one line:
``[t] coil2  ERROR  coil_short  5.007 ohm  conf 1.00  detected 5.006 s  isolated 5.057 s  ekf+parity``.
For users without rqt.
"""

from __future__ import annotations

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node

from actuator_sim.channels import TOPIC_DECISIONS
from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos

from .. import decision_codec
from ..decision_codec import ComponentStatus

NODE_NAME = "decision_monitor"


def stamp(t: float) -> str:
    """Sample time as given (sim time) or, for wall-clock stamps, as local time of day."""
    if math.isnan(t):
        return "?"
    if t > 1e8:
        return time.strftime("%H:%M:%S", time.localtime(t)) + f".{int(t * 1000) % 1000:03d}"
    return f"{t:.3f} s"


def line(c: ComponentStatus) -> str:
    if not c.decided:
        return f"{c.component:16s} {c.level_name:5s}  {c.message}"
    size = f"{c.magnitude:.6g} {c.unit}" if math.isfinite(c.magnitude) else "-"  # a provisional valve class: no size
    return (f"{c.component:16s} {c.level_name:5s}  {c.fault_class or '?':20s} {size}"
            f"  conf {c.confidence:.2f}  detected {stamp(c.detected_at)}  isolated {stamp(c.isolated_at)}"
            f"  {c.methods}  {c.agreement}")


class DecisionMonitor(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        q = ros_qos.latched(10)
        self.create_subscription(DiagnosticArray, TOPIC_DECISIONS, self._on_decisions, q)
        self.state: dict[str, tuple] = {}
        self.t0 = time.monotonic()
        self.lines = 0

    def _on_decisions(self, msg: DiagnosticArray) -> None:
        statuses = [decision_codec.decode(st) for st in msg.status]
        stale = [c for c in statuses if c.level == DiagnosticStatus.STALE]
        if len(stale) > 1 and all(self.state.get(c.component, ((None,),))[0][0] != DiagnosticStatus.STALE
                                  for c in stale):
            print(f"[{time.monotonic() - self.t0:7.2f} s] {len(stale)} components STALE  {stale[0].message}",
                  flush=True)
            self.lines += 1
            for c in stale:
                self.state[c.component] = ((c.level, None, c.message), math.nan)
        for c in statuses:
            key = (c.level, c.fault_class, "" if c.decided else c.message)
            prev = self.state.get(c.component)
            if prev is not None and prev[0] == key:
                m0 = prev[1]
                if not (abs(c.magnitude - m0) > 0.1 * max(abs(m0), 1e-12)):
                    continue  # same decision; magnitude moved less than 10 %
            first = c.component not in self.state
            self.state[c.component] = (key, c.magnitude)
            if first and c.level == DiagnosticStatus.OK:
                continue  # healthy at start: no line per component
            self.lines += 1
            print(f"[{time.monotonic() - self.t0:7.2f} s] {line(c)}", flush=True)


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, DecisionMonitor, argv=argv,
                        on_stop=lambda n: print(f"decision_monitor: {n.lines} decision lines", flush=True))


if __name__ == "__main__":
    sys.exit(main())
