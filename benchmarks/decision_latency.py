"""Wall-clock latency from an LVDT hard fault set at run time to its decision on /fdi/decisions
(issue target: <= 100 ms, also while demo.sh's recorder and monitors run).

    python benchmarks/decision_latency.py [--runs 5] [--lanes 1,2,3,4] [--mode {alone,demo,both}]

Each run is a fresh graph through ros2_ws/run on its own localhost ROS_DOMAIN_ID: sim_node
(built-in pilot profile, real time, runs until stopped), ekf_node, parity_node and fusion_node;
in mode demo also bag_recorder, sim_monitor and decision_monitor with demo.sh's parameters. Once
fusion_node reports fresh inputs and --warm s of healthy running passed (EKF warm-up: up to 3 s of
excitation; every decision must still be OK), this process sets fault.sensor_hard.lane<j> (+10V)
by a SetParameters call to sim_node: t0 just before the request; t1 when the first
spool_sensor<j> status at level ERROR arrives on /fdi/decisions (subscribed here, reliable,
transient local). Latency = t1 - t0. The stamps (sample times, wall clock at production) split
it: "detect"/"isolate" = detected_at/isolated_at - t0 (sample time until the symptom / the
decision's sample, incl. the parameter call; an LVDT the other three locate waits no isolation
delay since 2026-12-25, it waited 50 ms before), "pipe" = t1 -
isolated_at (that sample through sim batching, parity_node, fusion_node and DDS to here);
"response" = the SetParameters answer, "hard" = t0 to the class sensor_hard (the first decision
may name another spool sensor class; waited for up to 1 s after it; nan: not within that).
A fresh graph per run, not fault-clear + ~/reset: the reset keeps the adaptive scheme's sensor
gating and the EKF restarted without the lane, so a second run would not start from healthy.
Modes alternate run by run (both modes see the same background load). Exit code 1 with one line
when the graph does not come up, something is decided before the fault (or another component
with it) or the decision does not come within --timeout.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from live import ROOT, stop_all

DEMO_TOPICS = ("['/actuator/measurements', '/actuator/ground_truth', '/diagnostics', '/ekf/ddv/estimates', "
               "'/ekf/cyl1/estimates', '/ekf/cyl2/estimates', '/fdi/decisions', '/fdi/ekf_gating', "
               "'/fdi/parity_model']")  # ros2_ws/demo.sh's recorder topics


class Failed(Exception):
    """The one-line reason a run did not give a figure."""


def graph(mode: str, tmp: Path) -> list[tuple[str, list[str]]]:
    """(name, ros2_ws/run arguments) of the nodes of one run, sim_node last."""
    nodes = [("ekf_node", ["actuator_ekf", "ekf_node"]), ("parity_node", ["actuator_parity", "parity_node"]),
             ("fusion_node", ["fdi_fusion", "fusion_node"])]
    if mode == "demo":  # as ros2_ws/demo.sh starts them
        nodes += [("bag_recorder", ["actuator_sim", "bag_recorder", "--ros-args", "-p", f"output:={tmp / 'bag'}",
                                    "-p", f"topics:={DEMO_TOPICS}"]),
                  ("decision_monitor", ["fdi_fusion", "decision_monitor"]),
                  ("sim_monitor", ["actuator_sim", "sim_monitor", "--ros-args", "-p", "period:=1.0",
                                   "-p", "exit_after_idle:=2.0", "-p", "show_parity:=false"])]
    readers = 4 if mode == "demo" else 2  # measurement subscribers: ekf, parity (+ recorder, sim_monitor)
    return nodes + [("sim_node", ["actuator_sim", "sim_node", "--ros-args", "-p", f"wait_for_subscribers:={readers}"])]


def one_run(mode: str, lane: int, value: str, domain: int, a: argparse.Namespace) -> dict:
    """One fresh graph (logs and bag in a temporary directory), measured, stopped with SIGINT."""
    with tempfile.TemporaryDirectory(prefix="decision_latency_") as d:
        tmp = Path(d)
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        procs = {}
        for n, args in graph(mode, tmp):
            with open(tmp / f"{n}.log", "w") as log:
                procs[n] = subprocess.Popen([str(ROOT / "ros2_ws/run"), *args], env=env, stdout=log,
                                            stderr=subprocess.STDOUT)
        try:
            return measure(procs, tmp, mode, lane, value, domain, a)
        finally:
            stop_all(procs.values())


def measure(procs: dict, tmp: Path, mode: str, lane: int, value: str, domain: int, a: argparse.Namespace) -> dict:
    """Warm-up, the fault, the decision: in this process, on the graph ``procs``."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    from actuator_sim.ros.qos import latched

    component, name = f"spool_sensor{lane}", f"fault.sensor_hard.lane{lane}"
    rclpy.init(domain_id=domain)
    try:
        node = rclpy.create_node("decision_latency")
        s: dict = {"fresh": None, "false": None, "t1": None, "named": None}

        def on_decisions(msg: DiagnosticArray) -> None:
            now = time.time()
            for st in msg.status:
                kv = {k.key: k.value for k in st.values}
                if st.level != DiagnosticStatus.ERROR:
                    continue
                if st.hardware_id != component or "t0" not in s:
                    s["false"] = s["false"] or f"{st.hardware_id} {kv.get('fault_class')}"
                elif s["t1"] is None:
                    s.update(t1=now, first=kv)
                if st.hardware_id == component and kv.get("fault_class") == "sensor_hard" and s["named"] is None:
                    s["named"] = now

        def on_diagnostics(msg: DiagnosticArray) -> None:
            for st in msg.status:
                kv = {k.key: k.value for k in st.values}
                if st.name == "fusion_node: decisions" and int(kv.get("residual_frames", 0)) > 0 \
                        and not kv.get("stale") and s["fresh"] is None:
                    s["fresh"] = time.monotonic()

        node.create_subscription(DiagnosticArray, "/fdi/decisions", on_decisions, latched(10))
        node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 50)
        client = node.create_client(SetParameters, "/sim_node/set_parameters")

        def spin_until(done, timeout: float, what: str) -> None:
            end = time.monotonic() + timeout
            while not done():
                if time.monotonic() > end:
                    raise Failed(f"{mode} lane {lane}: {what}")
                for n, p in procs.items():
                    if p.poll() is not None:
                        last = (tmp / f"{n}.log").read_text().strip().splitlines()[-1:] or [""]
                        raise Failed(f"{mode} lane {lane}: {n} exited with code {p.returncode}: {last[0][:200]}")
                if s["false"]:
                    raise Failed(f"{mode} lane {lane}: false decision {s['false']} before/besides the fault")
                rclpy.spin_once(node, timeout_sec=0.005)

        spin_until(lambda: s["fresh"] is not None, a.startup_timeout,
                   f"graph not up within {a.startup_timeout:g} s (fusion_node's inputs fresh)")
        if not client.wait_for_service(timeout_sec=5.0):
            raise Failed(f"{mode} lane {lane}: /sim_node/set_parameters not available")
        spin_until(lambda: time.monotonic() - s["fresh"] > a.warm, a.warm + 5.0, "warm-up did not end")
        req = SetParameters.Request(parameters=[Parameter(name=name, value=ParameterValue(
            type=ParameterType.PARAMETER_STRING, string_value=value))])
        s["t0"] = time.time()
        future = client.call_async(req)
        spin_until(future.done, a.timeout, f"no answer to set_parameters within {a.timeout:g} s")
        t_resp = time.time()
        if not future.result().results[0].successful:
            raise Failed(f"{mode} lane {lane}: {name} refused: {future.result().results[0].reason}")
        spin_until(lambda: s["t1"] is not None, a.timeout - (t_resp - s["t0"]),
                   f"no {component} decision within {a.timeout:g} s of the request")
        spin_until(lambda: s["named"] is not None or time.time() - s["t1"] > 1.0, 2.0, "")
    finally:
        rclpy.try_shutdown()
    t0, t1, f = s["t0"], s["t1"], s["first"]
    ms = {"latency": t1, "response": t_resp, "detect": float(f["detected_at"]), "isolate": float(f["isolated_at"]),
          "named": s["named"] or float("nan")}
    return {k: 1e3 * (v - t0) for k, v in ms.items()} | {"pipe": 1e3 * (t1 - float(f["isolated_at"])),
                                                         "class": f"{f['fault_class']} ({f.get('methods', '?')})"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=5, help="runs per mode (default 5)")
    ap.add_argument("--lanes", default="1,2,3,4", help="LVDT lanes, cycled over the runs (default 1,2,3,4)")
    ap.add_argument("--mode", choices=("alone", "demo", "both"), default="both",
                    help="alone: the four nodes; demo: + demo.sh's recorder and monitors; both (default)")
    ap.add_argument("--value", choices=("+10V", "-10V", "0V"), default="+10V", help="the hard fault (default +10V)")
    ap.add_argument("--warm", type=float, default=6.0, help="s of healthy running before the fault (default 6)")
    ap.add_argument("--timeout", type=float, default=5.0, help="s from the request to the decision (default 5)")
    ap.add_argument("--startup-timeout", type=float, default=60.0, help="s for the graph to come up (default 60)")
    a = ap.parse_args()
    try:
        lanes = [int(x) for x in a.lanes.split(",")]
        assert lanes and all(1 <= j <= 4 for j in lanes)
    except (ValueError, AssertionError):
        ap.error("--lanes: comma-separated lanes 1..4")
    try:
        import rclpy  # noqa: F401
    except ImportError:
        print("decision_latency: no ROS 2 environment; run `source ros2_ws/env.sh` first", file=sys.stderr)
        return 1
    modes = ["alone", "demo"] if a.mode == "both" else [a.mode]
    res: dict[str, list[float]] = {m: [] for m in modes}
    print(f"{'mode':6s} {'run':>3s} {'lane':>4s}  {'latency':>8s} {'response':>8s} {'detect':>7s} {'isolate':>7s} "
          f"{'pipe':>6s}  {'first decision (methods)':30s} {'hard':>6s}")
    try:
        for i in range(a.runs):
            lane = lanes[i % len(lanes)]
            for k, m in enumerate(modes):
                domain = 150 + (os.getpid() + 2 * i + k) % 80  # tests and demo.sh use 1..100
                r = one_run(m, lane, a.value, domain, a)
                res[m].append(r["latency"])
                print(f"{m:6s} {i + 1:3d} {lane:4d}  {r['latency']:8.1f} {r['response']:8.1f} {r['detect']:7.1f} "
                      f"{r['isolate']:7.1f} {r['pipe']:6.1f}  {r['class']:30s} {r['named']:6.1f}", flush=True)
    except Failed as e:
        print(f"decision_latency: {e}", file=sys.stderr)
        return 1
    print(f"\nLVDT hard fault ({a.value}) set at run time -> decision on /fdi/decisions, wall clock (target <= 100 ms)")
    print(f"{'mode':6s} {'median ms':>10s} {'max ms':>8s} {'n':>3s}")
    for m, v in res.items():
        print(f"{m:6s} {statistics.median(v):10.1f} {max(v):8.1f} {len(v):3d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
