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

from actuator_sim.ros import main as ros_main
from actuator_sim.ros import qos as ros_qos

NODE_NAME = "decision_monitor"
LEVELS = {DiagnosticStatus.OK: "OK", DiagnosticStatus.WARN: "WARN", DiagnosticStatus.ERROR: "ERROR",
          DiagnosticStatus.STALE: "STALE"}


def stamp(value: str) -> str:
    """Sample time as given (sim time) or, for wall-clock stamps, as local time of day."""
    try:
        t = float(value)
    except ValueError:
        return value
    if t > 1e8:
        return time.strftime("%H:%M:%S", time.localtime(t)) + f".{int(t * 1000) % 1000:03d}"
    return f"{t:.3f} s"


def line(st: DiagnosticStatus) -> str:
    kv = {k.key: k.value for k in st.values}
    comp = st.hardware_id or st.name
    level = LEVELS.get(st.level, str(st.level))
    if st.level != DiagnosticStatus.ERROR:
        return f"{comp:16s} {level:5s}  {st.message}"
    return (f"{comp:16s} {level:5s}  {kv.get('fault_class', '?'):20s} {kv.get('magnitude', '?')} {kv.get('unit', '')}"
            f"  conf {kv.get('confidence', '?')}  detected {stamp(kv.get('detected_at', '?'))}  isolated "
            f"{stamp(kv.get('isolated_at', '?'))}  {kv.get('methods', '')}  {kv.get('agreement', '')}")


class DecisionMonitor(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        q = ros_qos.latched(10)
        self.create_subscription(DiagnosticArray, "/fdi/decisions", self._on_decisions, q)
        self.state: dict[str, tuple] = {}
        self.t0 = time.monotonic()
        self.lines = 0

    def _on_decisions(self, msg: DiagnosticArray) -> None:
        stale = [st for st in msg.status if st.level == DiagnosticStatus.STALE]
        if len(stale) > 1 and all(self.state.get(st.hardware_id, ((None,),))[0][0] != DiagnosticStatus.STALE
                                  for st in stale):
            print(f"[{time.monotonic() - self.t0:7.2f} s] {len(stale)} components STALE  {stale[0].message}",
                  flush=True)
            self.lines += 1
            for st in stale:
                self.state[st.hardware_id] = ((st.level, None, st.message), float("nan"))
        for st in msg.status:
            kv = {k.key: k.value for k in st.values}
            key = (st.level, kv.get("fault_class"), st.message if st.level != DiagnosticStatus.ERROR else "")
            comp = st.hardware_id or st.name
            try:
                mag = float(kv.get("magnitude", "nan"))
            except ValueError:
                mag = float("nan")
            prev = self.state.get(comp)
            if prev is not None and prev[0] == key:
                m0 = prev[1]
                if not (abs(mag - m0) > 0.1 * max(abs(m0), 1e-12)):
                    continue  # same decision; magnitude moved less than 10 %
            first = comp not in self.state
            self.state[comp] = (key, mag)
            if first and st.level == DiagnosticStatus.OK:
                continue  # healthy at start: no line per component
            self.lines += 1
            print(f"[{time.monotonic() - self.t0:7.2f} s] {line(st)}", flush=True)


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, DecisionMonitor, argv=argv,
                        on_stop=lambda n: print(f"decision_monitor: {n.lines} decision lines", flush=True))


if __name__ == "__main__":
    sys.exit(main())
