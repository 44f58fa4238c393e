"""sim_monitor: a terminal view of the simulated actuator, one line at a time.

Prints a status line every ``period`` seconds (demand, ram position, LVDT lane spread, coil
currents, chamber pressures), a line whenever a fault starts or ends according to
``/actuator/ground_truth``, and, when an EKF node runs, its latest parameter estimates
(``/ekf/ddv/estimates``, ``/ekf/cyl1/estimates``, ``/ekf/cyl2/estimates``; read by channel name),
and, when a parity node runs, a line whenever the set of alarming residuals of
``/parity/residuals`` changes (a residual counts as alarming for ``alarm_hold`` s after its last
alarm, so that a statistic hovering at its threshold does not flood the terminal).
With ``exit_after_idle`` > 0 it exits once measurements stopped for
that long (the end of a scenario).
"""

from __future__ import annotations

import sys
import time

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ..channels import EKF_FILTERS, TOPIC_GROUND_TRUTH, TOPIC_MEASUREMENTS, TOPIC_RESIDUALS, ekf_topic
from ..channels import MEASUREMENT_INDEX as M
from ..ros import main as ros_main
from ..ros import qos as ros_qos
from ..ros.params import Param, config_defaults, declare

NODE_NAME = "sim_monitor"
PARAMS = [
    Param("period", 1.0, "Seconds (sim time) between status lines", 0.01, 3600.0, read_only=True),
    Param("show_parity", True, "Print the parity residuals' alarms as they change", read_only=True),
    Param("alarm_hold", 0.5, "Seconds (sim time) a residual stays listed after its last alarm", 0.0, 60.0,
          read_only=True),
    Param("exit_after_idle", 0.0, "Exit after this many seconds without measurements (0 = never)", 0.0, 3600.0,
          read_only=True),
]


def compact(residuals: tuple[str, ...]) -> str:
    """``primary[u_independent yi_independent] set_of_models[lane2 lane3]`` from residual names."""
    if not residuals:
        return "none"
    groups: dict[str, list[str]] = {}
    for r in residuals:
        family, _, name = r.partition(".")
        groups.setdefault(family, []).append(name.replace("_independent", "-indep"))
    return "  ".join(f"{f}[{' '.join(n)}]" for f, n in groups.items())


class SimMonitor(Node):
    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        v = declare(self, PARAMS, config_defaults("actuator_sim", "sim_monitor.yaml", NODE_NAME))
        self.period = v["period"]
        self.idle = v["exit_after_idle"]
        self.create_subscription(JointState, TOPIC_MEASUREMENTS, self._on_measurement, ros_qos.reliable(1000))
        self.create_subscription(JointState, TOPIC_GROUND_TRUTH, self._on_truth, 100)
        self.estimates: dict[str, dict[str, float]] = {}
        for f in EKF_FILTERS:
            self.create_subscription(JointState, ekf_topic(f),
                                     lambda m, f=f: self.estimates.__setitem__(f, dict(zip(m.name, m.position))), 10)
        if v["show_parity"]:
            self.create_subscription(JointState, TOPIC_RESIDUALS, self._on_residuals, ros_qos.reliable(1000))
        self.alarming: tuple[str, ...] = ()
        self.last_alarm: dict[str, float] = {}
        self.hold = v["alarm_hold"]
        self.faults: dict[str, float] = {}
        self.t0: int | None = None
        self.next_line = 0.0
        self.last_rx = time.monotonic()
        self.count = 0
        self.started = False

    def _t(self, msg: JointState) -> float:
        ns = ros_main.stamp_ns(msg)
        if self.t0 is None:
            self.t0 = ns
        return (ns - self.t0) / 1e9

    def _on_measurement(self, msg: JointState) -> None:
        self.last_rx = time.monotonic()
        self.started = True
        self.count += 1
        t = self._t(msg)
        if t < self.next_line:
            return
        self.next_line = t + self.period
        v = np.asarray(msg.position)
        lv = v[M["yS1"]:M["yS1"] + 4]
        cur = v[M["i1"]:M["i1"] + 4]
        print(f"t={t:8.3f} s  x_cmd {v[M['x_cmd']] * 1e3:+6.2f} mm  x_ram {v[M['x_ram']] * 1e3:+6.2f} mm  "
              f"LVDT spread {lv.max() - lv.min():5.2f} V  i [{' '.join(f'{c:+5.2f}' for c in cur)}] A  "
              f"pA1-pB1 {(v[M['pA1']] - v[M['pB1']]) / 1e5:+6.1f} bar", flush=True)
        line = self._estimate_line()
        if line:
            print(f"{'':12s}EKF  {line}", flush=True)

    def _estimate_line(self) -> str:
        d = self.estimates.get("ddv")
        parts = []
        if d:
            r = " ".join(f"{d.get(f'coil_resistance_{j}', float('nan')):5.2f}" for j in range(1, 5))
            b = " ".join(f"{d.get(f'sensor_bias_{j}', float('nan')):+5.2f}" for j in range(1, 5))
            parts.append(f"R [{r}] ohm  F_C {d.get('coulomb_friction', float('nan')):5.2f} N  S_b [{b}] V")
        for f in ("cyl1", "cyl2"):
            c = self.estimates.get(f)
            if c:
                parts.append(f"K_Li{f[-1]} {c.get('inner_leakage', float('nan')):.2e}")
        return "  ".join(parts)

    def _on_residuals(self, msg: JointState) -> None:
        t = self._t(msg)
        for n, v in zip(msg.name, msg.position):
            if v > 0.5 and (n.endswith(".alarm_mean") or n.endswith(".alarm_var")):
                self.last_alarm[n.rsplit(".", 1)[0]] = t
        now = tuple(sorted(n for n, ta in self.last_alarm.items() if t - ta <= self.hold))
        if now != self.alarming:
            print(f"t={t:8.3f} s  PARITY alarms: {compact(now)}", flush=True)
            self.alarming = now

    def _on_truth(self, msg: JointState) -> None:
        t = self._t(msg)
        now = {n: v for n, v in zip(msg.name, msg.position) if n.startswith("fault.")}
        for n in sorted(set(now) - set(self.faults)):
            print(f"t={t:8.3f} s  FAULT ON   {n} = {now[n]:g}", flush=True)
        for n in sorted(set(self.faults) - set(now)):
            print(f"t={t:8.3f} s  fault off  {n}", flush=True)
        self.faults = now

    def finished(self) -> bool:
        return self.idle > 0 and self.started and time.monotonic() - self.last_rx > self.idle


def main(argv: list[str] | None = None) -> int:
    return ros_main.run(NODE_NAME, SimMonitor, done=lambda n: n.finished(),
                        on_stop=lambda n: print(f"sim_monitor: {n.count} measurement frames seen", flush=True),
                        argv=argv)


if __name__ == "__main__":
    sys.exit(main())
