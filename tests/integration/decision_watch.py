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
    ... --run SCENARIO [--record BAG]                    first start a run of a running sim_node (its
                                                         ``hold`` and ``scenario`` set at once, the
                                                         recorder's ``output`` switched to BAG, then the
                                                         hold released): watched from its first sample,
                                                         the new bag holding all of it; exit 2 if a
                                                         node refuses

Prints JSON (and writes it to ``--out FILE`` if given): every component decided (level ERROR)
with class, magnitude, detection and isolation time (sample time, s), and the last summary of
stale inputs. The fusion core latches its decisions: a component reported OK after a decision
was cleared (``~/reset``, or a source restart: a new sim_node while the graph runs) is dropped,
so that a watcher started before a new run does not count the latched decision of the run before.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from actuator_sim.channels import TOPIC_DECISIONS
from actuator_sim.ros import qos as ros_qos
from actuator_sim.tools.sim_param import call
from fdi_fusion import decision_codec


def _set(node, target: str, timeout: float, **values: bool | str) -> None:
    """Set parameters of ``target`` in one call (atomic for the node's callback); RuntimeError
    with the node's reason when it refuses."""
    params = [Parameter(n, value=v).to_parameter_msg() for n, v in values.items()]  # rclpy's conversion
    res = call(node, SetParameters, f"{target}/set_parameters", SetParameters.Request(parameters=params), timeout)
    refused = [r.reason for r in res.results if not r.successful]
    if refused:
        raise RuntimeError(f"{target} refused {sorted(values)}: {refused[0]}")


def start_run(node, scenario: str, bag: str | None, timeout: float) -> None:
    """A new run of the running sim_node: held while it loads ``scenario`` and the recorder
    switches to ``bag``, then released (its first sample waits for the start conditions)."""
    _set(node, "/sim_node", timeout, hold=True, scenario=scenario)
    if bag:
        _set(node, "/bag_recorder", timeout, output=bag)
    _set(node, "/sim_node", timeout, hold=False)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--component", default=None)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--seconds", type=float, default=None)
    ap.add_argument("--classes", default=None, help="space-separated classes the component must reach")
    ap.add_argument("--until-signal", action="store_true")
    ap.add_argument("--out", default=None, help="also write the JSON result to this file")
    ap.add_argument("--settle", type=float, default=1.5, help="keep watching this long after the decision "
                    "(a decision may be refined by later evidence)")
    ap.add_argument("--run", default=None, metavar="SCENARIO", help="start this run of sim_node first")
    ap.add_argument("--record", default=None, metavar="BAG", help="with --run: the recorder's new bag")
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
        for c in map(decision_codec.decode, msg.status):
            if c.decided:
                decided[c.component] = {
                    "class": c.fault_class, "magnitude": c.magnitude, "detected_at": c.detected_at,
                    "isolated_at": c.isolated_at, "methods": c.methods,
                    "named_at": c.classified_at}  # the sample time the current class was first named
            elif c.level == DiagnosticStatus.STALE:
                stale.append(c.component)
            elif c.level == DiagnosticStatus.OK:
                decided.pop(c.component, None)  # cleared (see the module docstring)

    node.create_subscription(DiagnosticArray, TOPIC_DECISIONS, on_msg, ros_qos.latched(10))
    if a.run:
        try:
            start_run(node, a.run, a.record, timeout=20.0)
        except (RuntimeError, TimeoutError) as e:
            print(f"decision_watch: {e}", file=sys.stderr, flush=True)
            return 2
        print("decision_watch: run started", file=sys.stderr, flush=True)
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
    result = json.dumps({"frames": frames[0], "decided": decided, "stale": stale})
    print(result, flush=True)
    if a.out:  # apart from the log: whatever rclpy's shutdown writes after it cannot follow it there
        with open(a.out, "w") as f:
            f.write(result + "\n")
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
