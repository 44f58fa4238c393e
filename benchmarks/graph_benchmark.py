"""The whole four-node graph live at 1 kHz on this machine: CPU per node, dropped samples and the
parity-path latency (measurement stamp to the fusion core's update it causes); and fdi_analyze's
speed on a 1 kHz bag (issue 6 targets: no drops, p99 < 5 ms; analysis >= 10x real time, one core).

    python benchmarks/graph_benchmark.py [--seconds 20] [--repeats 3] [--skip-live] [--skip-analyze] [--profile]

Live: sim_node (real time, built-in pilot profile, wall-clock stamps), ekf_node, parity_node and
fusion_node as processes through ros2_ws/run, each on its own ROS_DOMAIN_ID-isolated localhost
graph; CPU from /proc over the measured window; drops from the nodes' /diagnostics counters
(accepted samples against sim_node's published ones); latency from fusion_node's /diagnostics
(median and p99 over its last 20 000 residual frames). Analysis: a 20 s bag made with
actuator_sim's simulate tool, analysed in-process (one core), median of --repeats runs; with
--profile, one more run under cProfile: the shares of the EKF filter bank, the parity generator
and the fusion core in the analysis time (cProfile inflates small calls: shares, not speeds).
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

import yaml
from live import ROOT, cpu_seconds, stop_all

NODES = [("ekf", "actuator_ekf", "ekf_node"), ("parity", "actuator_parity", "parity_node"),
         ("fusion", "fdi_fusion", "fusion_node")]


def collect_diagnostics(until, domain: int) -> dict[str, dict[str, str]]:
    """The last /diagnostics values per status name, collected until ``until()`` is true."""
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray

    rclpy.init()
    node = rclpy.create_node("graph_benchmark")
    last: dict[str, dict[str, str]] = {}

    def on(msg: DiagnosticArray) -> None:
        for st in msg.status:
            last[st.name] = {kv.key: kv.value for kv in st.values} | {"_message": st.message}

    node.create_subscription(DiagnosticArray, "/diagnostics", on, 50)
    while not until():
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_node()
    rclpy.try_shutdown()
    return last


def live(seconds: float, domain: int, batch_period: dict[str, float] | None = None) -> dict:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    run = str(ROOT / "ros2_ws/run")
    batch_period = batch_period or {}

    def args(name: str) -> list[str]:
        return ["--ros-args", "-p", f"batch_period:={batch_period[name]}"] if name in batch_period else []

    procs = {name: subprocess.Popen([run, pkg, exe, *args(name)], env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for name, pkg, exe in NODES}
    procs["sim"] = subprocess.Popen([run, "actuator_sim", "sim_node", "--ros-args", "-p", "wait_for_subscribers:=2",
                                     "-p", f"duration:={seconds + 8.0}"], env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    cpu: dict[str, float] = {}
    t_start = time.monotonic()
    state = {"phase": 0, "c0": {}, "w0": 0.0, "sim_end": None}

    def until() -> bool:
        """6 s start-up, then the CPU window, then until sim_node ended its run and 3 s more
        (the final counters: every sample published and accepted)."""
        now = time.monotonic()
        if state["phase"] == 0 and now - t_start > 6.0:
            state.update(phase=1, c0={n: cpu_seconds(p.pid) for n, p in procs.items()}, w0=now)
        elif state["phase"] == 1 and now - state["w0"] > seconds:
            cpu.update({n: (cpu_seconds(p.pid) - state["c0"][n]) / (now - state["w0"]) for n, p in procs.items()})
            state["phase"] = 2
        elif state["phase"] == 2 and procs["sim"].poll() is not None:
            state["sim_end"] = state["sim_end"] or now
            return now - state["sim_end"] > 3.0
        return now - t_start > seconds + 60.0

    try:
        diag = collect_diagnostics(until, domain)
    finally:
        stop_all(procs.values())
    sim = diag.get("sim_node: simulation", {})
    par = diag.get("parity_node: residuals", {})
    ekf = diag.get("ekf_node: ddv filter", {})
    fus = diag.get("fusion_node: decisions", {})
    published = int(sim.get("samples_published", 0))
    return {"cpu": cpu, "published": published, "parity_accepted": int(par.get("accepted", 0)),
            "parity_gaps": int(par.get("gaps", 0)), "ekf_accepted": int(ekf.get("accepted", 0)),
            "ekf_gaps": int(ekf.get("gaps", 0)), "fusion_frames": int(fus.get("residual_frames", 0)),
            "latency_median_ms": float(fus.get("parity_latency_ms_median", "nan")),
            "latency_p99_ms": float(fus.get("parity_latency_ms_p99", "nan")), "sim_lag_ms": sim.get("max_lag_ms")}


def analyze_speed(repeats: int, profile: bool = False) -> list[float]:
    from actuator_sim.tools.simulate import run as simulate
    from fdi_fusion.analysis import analyze_bag

    with tempfile.TemporaryDirectory() as d:
        sc = Path(d) / "bench.yaml"
        sc.write_text(yaml.safe_dump({"name": "bench", "duration": 20.0, "seed": 5,
                                      "profile": {"type": "pilot", "amplitude": 0.01},
                                      "faults": [{"kind": "coil_short", "lane": 2, "magnitude": 0.5, "onset": 10.0}]}))
        simulate(str(sc), f"{d}/bag", progress=False)
        speeds = []
        for _ in range(repeats):
            a = analyze_bag(f"{d}/bag")
            speeds.append(a.speed)
        if profile:
            print_shares(f"{d}/bag")
        return speeds


def print_shares(bag: str) -> None:
    """Shares of the three cores in fdi_analyze's time, from cProfile's cumulative times."""
    import cProfile
    import pstats

    from fdi_fusion.analysis import analyze_bag

    prof = cProfile.Profile()
    prof.runcall(analyze_bag, bag)
    stats = pstats.Stats(prof).stats
    parts = {"EKF filter bank": ("filters.py", "process"), "parity generator": ("generator.py", "process"),
             "fusion core (residual frames)": ("fusion.py", "update_parity"),
             "fusion core (estimate frames)": ("fusion.py", "update_ekf")}
    cum = {}
    for name, (file, func) in parts.items():
        cum[name] = sum(v[3] for (f, _, fn), v in stats.items() if f.endswith(file) and fn == func)
    total = sum(cum.values())
    print("  shares of the analysis time (cProfile): " + ", ".join(f"{n} {100 * c / total:.0f} %"
                                                                   for n, c in cum.items()))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-live", action="store_true")
    ap.add_argument("--skip-analyze", action="store_true")
    ap.add_argument("--profile", action="store_true", help="also print where fdi_analyze's time goes")
    ap.add_argument("--batch-period", action="append", default=[], metavar="NODE=S",
                    help="batch_period of ekf, parity or fusion (s; default: the config files), e.g. fusion=0.005")
    a = ap.parse_args()
    if not a.skip_analyze:
        s = analyze_speed(a.repeats, a.profile)
        print(f"fdi_analyze on a 20 s 1 kHz bag, one process: median {statistics.median(s):.2f}x real time "
              f"(runs: {', '.join(f'{x:.2f}' for x in s)}; targets: issue 6 >= 10x for the analysis, issue 11 "
              f">= 30x for the whole process)")
    if not a.skip_live:
        periods = {k: float(v) for k, v in (b.split("=", 1) for b in a.batch_period)}
        r = live(a.seconds, domain=100 + os.getpid() % 50, batch_period=periods)
        cpu = ", ".join(f"{n} {v:.2f}" for n, v in r["cpu"].items())
        total = sum(r["cpu"].values())
        print(f"live graph at 1 kHz, {a.seconds:.0f} s: CPU (cores) {cpu}; total {total:.2f} of 2")
        pub = r["published"]
        print(f"  sim published {pub} samples; parity accepted {r['parity_accepted']} ({r['parity_gaps']} gaps), "
              f"ekf accepted {r['ekf_accepted']} ({r['ekf_gaps']} gaps), fusion residual frames {r['fusion_frames']}; "
              f"dropped (published - accepted): parity {pub - r['parity_accepted']}, ekf {pub - r['ekf_accepted']}")
        print(f"  parity-path latency (stamp -> fusion update): median {r['latency_median_ms']:.2f} ms, "
              f"p99 {r['latency_p99_ms']:.2f} ms (target p99 < 5 ms); sim max lag {r['sim_lag_ms']} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
