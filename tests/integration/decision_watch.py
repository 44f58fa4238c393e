#!/usr/bin/env python3
"""Watch /fdi/decisions for the fusion integration tests (waits on the topic, never sleeps).

    decision_watch.py --component coil2 [--timeout S]    until that component is decided (exit 0)
    decision_watch.py --component coil2 --classes "coil_voltage"
                                                         until it is decided with one of these classes
                                                         (a class may be refined by later evidence)
    decision_watch.py --until-signal                     collect until SIGINT (or --timeout), saying
                                                         "first frame" on stderr when matched
    decision_watch.py --seconds S                        collect for S seconds from the first frame
                                                         (exit 0; at most --timeout s in all: a match
                                                         can take seconds on a busy machine)

Prints JSON: every component decided (level ERROR) with class, magnitude, detection and
isolation time (sample time, s), and the last summary of stale inputs. The fusion core latches
its decisions: a component reported OK after a decision was cleared (``~/reset``, or a source
restart: a new sim_node while the graph runs) and is dropped, so that a watcher started before a
new run does not count the latched decision of the run before.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--component", default=None)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--seconds", type=float, default=None)
    ap.add_argument("--classes", default=None, help="space-separated classes the component must reach")
    ap.add_argument("--until-signal", action="store_true")
    ap.add_argument("--settle", type=float, default=1.5, help="keep watching this long after the decision "
                    "(a decision may be refined by later evidence)")
    a = ap.parse_args()
    stop: list[int] = []
    if a.until_signal:  # our handler: rclpy's would shut the context down under spin_once
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        signal.signal(signal.SIGINT, lambda signum, _frame: stop.append(signum))
    else:
        rclpy.init()
    node = rclpy.create_node("decision_watch")
    decided: dict[str, dict] = {}
    stale: list[str] = []
    frames = [0]
    first: list[float | None] = [None]  # when the first frame came

    def on_msg(msg: DiagnosticArray) -> None:
        frames[0] += 1
        if frames[0] == 1:
            print("decision_watch: first frame", file=sys.stderr, flush=True)
        stale.clear()
        for st in msg.status:
            kv = {k.key: k.value for k in st.values}
            if st.level == DiagnosticStatus.ERROR:
                decided[st.hardware_id] = {
                    "class": kv.get("fault_class"), "magnitude": float(kv.get("magnitude", "nan")),
                    "detected_at": float(kv.get("detected_at", "nan")),
                    "isolated_at": float(kv.get("isolated_at", "nan")), "methods": kv.get("methods", ""),
                    # the sample time the current class was first named
                    "named_at": float(kv.get("classified_at", "nan"))}
            elif st.level == DiagnosticStatus.STALE:
                stale.append(st.hardware_id)
            elif st.level == DiagnosticStatus.OK:
                decided.pop(st.hardware_id, None)  # cleared (see the module docstring)

    q = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(DiagnosticArray, "/fdi/decisions", on_msg, q)
    started = time.monotonic()
    t_end = started + a.timeout
    ok = a.seconds is not None or a.until_signal
    while time.monotonic() < t_end and not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
        if a.seconds is not None and frames[0] and first[0] is None:
            first[0] = time.monotonic()
            t_end = min(t_end, first[0] + a.seconds)
        reached = a.component in decided and (a.classes is None
                                               or decided[a.component]["class"] in a.classes.split())
        if a.component and reached and not ok:
            ok = True
            t_end = min(t_end, time.monotonic() + a.settle)
    print(json.dumps({"frames": frames[0], "decided": decided, "stale": stale}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
