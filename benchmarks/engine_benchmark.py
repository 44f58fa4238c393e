"""Scaling of the distributed engine (fdi_fusion.engine, Dask distributed) on this machine.

    python benchmarks/engine_benchmark.py [--bags 8] [--seconds 60] [--suite src/fdi_fusion/suites/ci.yaml]

Prints, side by side in one run:
- a fleet of ``--bags`` simulated bags of ``--seconds`` s through ``fdi_analyze`` (the fleet
  mode, plots off) on a local cluster of 1 and of 2 workers: wall time, and the ratio;
- the evaluation suite serially (``--jobs 1``, in one process) and on a local cluster of 2
  workers: wall time and the ratio;
- the engine's overhead per task: 200 tasks that do nothing, on 2 workers, wall time per task;
- the cluster's start-up time.
The wall times include the cluster's start (what a user waits for); the target of issue 14 is
a ratio >= 1.8 on 2 cores.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import shutil
import tempfile
import time
from pathlib import Path

import yaml

from actuator_sim.tools.simulate import run as simulate
from fdi_fusion.engine import Engine
from fdi_fusion.suite import expand, run_suite
from fdi_fusion.tools import fdi_analyze

SCENARIO = {"name": "bench", "seed": 0, "rate": 1000,
            "profile": {"type": "pilot", "amplitude": 0.008, "bandwidth": 2.0, "mean_interval": 0.5},
            "faults": [{"kind": "coil_short", "lane": 2, "magnitude": 0.5}]}


def nothing(k: int) -> int:
    return k


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bags", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--suite", default=str(Path(__file__).resolve().parents[1] / "src" / "fdi_fusion" / "suites"
                                           / "ci.yaml"))
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="engine_bench_"))
    try:
        fleet = tmp / "fleet"
        fleet.mkdir()
        t0 = time.perf_counter()
        for k in range(a.bags):
            sc = dict(SCENARIO, name=f"bench{k}", seed=k, duration=a.seconds)
            sc["faults"] = [dict(SCENARIO["faults"][0], onset=a.seconds * 0.6)]
            path = tmp / f"bench{k}.yaml"
            path.write_text(yaml.safe_dump(sc))
            simulate(str(path), str(fleet / f"bag{k}"), progress=False)
        print(f"{a.bags} bags of {a.seconds:.0f} s simulated in {time.perf_counter() - t0:.1f} s")
        fleet_wall = {}
        for workers in (1, 2):
            for b in fleet.glob("*_analysis"):
                shutil.rmtree(b)
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):  # the tool's lines per bag
                rc = fdi_analyze.main([str(fleet), "--workers", str(workers), "--no-plots", "--quiet",
                                       "--out", str(tmp / f"report{workers}")])
            fleet_wall[workers] = time.perf_counter() - t0
            assert rc == 0, f"fdi_analyze returned {rc}"
        specs = expand(yaml.safe_load(Path(a.suite).read_text()))
        suite_wall = {}
        for jobs in (1, 2):
            t0 = time.perf_counter()
            run_suite(specs, jobs=jobs)
            suite_wall[jobs] = time.perf_counter() - t0
        t0 = time.perf_counter()
        with Engine(workers=2) as engine:
            start = time.perf_counter() - t0
            engine.map(nothing, list(range(10)), [str(k) for k in range(10)])  # connections made
            t1 = time.perf_counter()
            n = 200
            engine.map(nothing, list(range(n)), [str(k) for k in range(n)])
            per_task = (time.perf_counter() - t1) / n
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"fleet of {a.bags} x {a.seconds:.0f} s bags (fdi_analyze): 1 worker {fleet_wall[1]:.1f} s, "
          f"2 workers {fleet_wall[2]:.1f} s: ratio {fleet_wall[1] / fleet_wall[2]:.2f}")
    print(f"suite {Path(a.suite).name} ({len(specs)} runs): serial {suite_wall[1]:.1f} s, 2 workers "
          f"{suite_wall[2]:.1f} s: ratio {suite_wall[1] / suite_wall[2]:.2f}")
    print(f"engine: local cluster of 2 workers up in {start:.2f} s; {per_task * 1e3:.2f} ms per task that does "
          f"nothing ({n} tasks)")


if __name__ == "__main__":
    main()
