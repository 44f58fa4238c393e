"""Shared helpers of the benchmarks: CPU time of a process, a node's CPU on a live 1 kHz stream."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process (s), from /proc."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def node_cpu(package: str, executable: str, seconds: float, domain: int, settle: float = 5.0) -> float:
    """Cores used by ``package executable`` while sim_node feeds it at 1 kHz (real time)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    run = str(ROOT / "ros2_ws/run")
    node = subprocess.Popen([run, package, executable], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    sim = subprocess.Popen([run, "actuator_sim", "sim_node", "--ros-args", "-p", "wait_for_subscribers:=1"],
                           env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(settle)  # start-up and discovery
        c0, w0 = cpu_seconds(node.pid), time.monotonic()
        time.sleep(seconds)
        return (cpu_seconds(node.pid) - c0) / (time.monotonic() - w0)
    finally:
        for p in (sim, node):
            p.send_signal(signal.SIGINT)
            p.wait(timeout=20)


def stop_all(procs) -> None:
    """SIGINT to every process, then wait for each (killed if it is still running after 20 s)."""
    for p in procs:
        p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
