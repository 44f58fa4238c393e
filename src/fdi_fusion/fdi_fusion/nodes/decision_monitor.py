"""decision_monitor: the fault decisions in a terminal, one line each time one changes.

Subscribes ``/fdi/decisions`` (transient local: a monitor started late sees the current state)
and prints, per component whose level, class or magnitude changes, one line:
``[t] coil2  ERROR  coil_short  5.007 ohm  conf 1.00  detected 5.006 s  isolated 5.057 s  ekf+parity``.
For users without rqt.
"""

from __future__ import annotations

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from actuator_sim import ros_main

NODE_NAME = "decision_monitor"
LEVELS = {DiagnosticStatus.OK: "OK", DiagnosticStatus.WARN: "WARN", DiagnosticStatus.ERROR: "ERROR",
          DiagnosticStatus.STALE: "STALE"}


def line(st: DiagnosticStatus) -> str:
    kv = {k.key: k.value for k in st.values}
    comp = st.hardware_id or st.name
    level = LEVELS.get(st.level, str(st.level))
    if st.level != DiagnosticStatus.ERROR:
        return f"{comp:16s} {level:5s}  {st.message}"
    return (f"{comp:16s} {level:5s}  {kv.get('fault_class', '?'):20s} {kv.get('magnitude', '?')} {kv.get('unit', '')}"
            f"  conf {kv.get('confidence', '?')}  detected {kv.get('detected_at', '?')} s  isolated "
            f"{kv.get('isolated_at', '?')} s  {kv.get('methods', '')}  {kv.get('agreement', '')}")


class DecisionMonitor(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        q = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.create_subscription(DiagnosticArray, "/fdi/decisions", self._on_decisions, q)
        self.state: dict[str, tuple] = {}
        self.t0 = time.monotonic()
        self.lines = 0

    def _on_decisions(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            kv = {k.key: k.value for k in st.values}
            key = (st.level, kv.get("fault_class"), kv.get("magnitude"),
                   st.message if st.level != DiagnosticStatus.ERROR else "")
            comp = st.hardware_id or st.name
            if self.state.get(comp) == key:
                continue
            first = comp not in self.state
            self.state[comp] = key
            if first and st.level == DiagnosticStatus.OK:
                continue  # healthy at start: no line per component
            self.lines += 1
            print(f"[{time.monotonic() - self.t0:7.2f} s] {line(st)}", flush=True)


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, DecisionMonitor, argv=argv,
                        on_stop=lambda n: print(f"decision_monitor: {n.lines} decision lines", flush=True))


if __name__ == "__main__":
    sys.exit(main())
