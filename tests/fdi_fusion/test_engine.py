"""The distributed engine (fdi_fusion.engine, Dask distributed) behind fdi_analyze's fleets and
fdi_evaluate's suites, on a local cluster of 2 workers: a fleet of small bags with a bad one is
analysed bag by bag as alone and reported; a suite gives the serial results; a worker killed by
its PID in the middle of a suite loses no run and repeats none; a 2-minute slice of the soak
suite decides its faults and nothing else."""

from __future__ import annotations

import copy
import json
import os
import signal
from pathlib import Path

import pytest
import yaml

from actuator_sim.tools.simulate import run as simulate
from fdi_fusion.analysis import analyze_bag
from fdi_fusion.engine import Engine, EngineError
from fdi_fusion.fleet import find_bags, fleet_report, write_report
from fdi_fusion.suite import expand, run_suite
from fdi_fusion.tools import fdi_analyze, fdi_evaluate

SOAK = Path(__file__).resolve().parents[2] / "src" / "fdi_fusion" / "suites" / "soak.yaml"

SCENARIO = """name: {name}
duration: 3.0
seed: {seed}
profile: {{type: pilot, duration: 3.0, amplitude: 0.008, bandwidth: 2.0, mean_interval: 0.5}}
faults:
  - {{kind: {kind}, lane: {lane}, magnitude: {magnitude}, onset: 1.2}}
"""
FLEET = [("bias2", 3, "sensor_bias", 2, 0.5, "spool_sensor2"), ("open3", 4, "coil_break", 3, 1.0, "coil3")]
# six short runs: enough that one is running on the worker the test kills
SUITE = {"name": "engine", "duration": 2.5, "onset": 1.2, "seeds": [3, 4],
         "profiles": {"pilot": {"type": "pilot", "amplitude": 0.01}},
         "faults": [{"kind": "coil_short", "lanes": [1, 2], "magnitudes": [0.5]},
                    {"kind": "sensor_bias", "lanes": [4], "magnitudes": [0.5]}]}


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    """Two simulated bags with ground truth, a bag whose files are garbage, and a plain file."""
    root = tmp_path_factory.mktemp("fleet")
    bags = root / "bags"
    bags.mkdir()
    for name, seed, kind, lane, magnitude, _ in FLEET:
        path = root / f"{name}.yaml"
        path.write_text(SCENARIO.format(name=name, seed=seed, kind=kind, lane=lane, magnitude=magnitude))
        simulate(str(path), str(bags / name), progress=False)
    bad = bags / "broken"
    bad.mkdir()
    (bad / "metadata.yaml").write_text("not: [a, bag\n")
    (bad / "broken_0.mcap").write_bytes(b"\x89MCAP0\r\n" + b"\0" * 64)
    (root / "notes.txt").write_text("not a bag")
    return root


def outcome(o) -> tuple:
    return o.spec.label, o.results, o.false_decisions, o.first_symptom


@pytest.fixture(scope="module")
def serial() -> dict:
    """SUITE's runs one after the other in this process (--jobs 1): label -> outcome."""
    return {o.spec.label: outcome(o) for o in run_suite(expand(SUITE), jobs=1)}


def test_find_bags_takes_bags_and_directories_of_bags_and_names_the_rest(fleet):
    bags, problems = find_bags([str(fleet / "bags"), str(fleet / "bags" / "bias2"), str(fleet / "notes.txt"),
                                str(fleet / "missing"), str(fleet)])
    assert [b.rsplit("/", 1)[1] for b in bags] == ["bias2", "broken", "open3"]  # each once, sorted
    assert {p["bag"].rsplit("/", 1)[1]: p["reason"] for p in problems} == {
        "notes.txt": "not a bag directory (a rosbag2 bag is a directory)",
        "missing": "no such file or directory",
        fleet.name: "neither a bag nor a directory holding bags"}


def test_a_fleet_with_a_bad_bag_is_analysed_and_reported_bag_by_bag(fleet, tmp_path, capsys):
    rc = fdi_analyze.main([str(fleet / "bags"), str(fleet / "notes.txt"), "--workers", "2", "--out",
                           str(tmp_path / "report"), "--no-plots", "--quiet"])
    assert rc == 1  # some bags could not be read: said in the exit code, the others analysed
    report = json.loads((tmp_path / "report" / "fleet.json").read_text())
    assert report["bags"] == 4 and report["analysed"] == 2 and report["engine"]["workers"] == 2
    reasons = {u["bag"].rsplit("/", 1)[1]: u["reason"] for u in report["unreadable"]}
    assert set(reasons) == {"broken", "notes.txt"} and "broken" in reasons["broken"]
    assert report["with_ground_truth"] == 2 and report["false_decisions"] == 0
    assert report["faults_classified"] == report["faults"] == 2
    for name, _, _, _, _, component in FLEET:
        bag = str(fleet / "bags" / name)
        per_bag = next(b for b in report["per_bag"] if b["bag"] == bag)
        alone = analyze_bag(bag)  # in this process, as `fdi_analyze BAG`
        assert [(d["component"], d["class"], d["isolated_at"], d["magnitude"]) for d in per_bag["decisions"]] == [
            (d.component, d.fault_class, d.isolated_at, d.magnitude)
            for d in sorted(alone.decisions.values(), key=lambda d: d.isolated_at)]
        assert [d["component"] for d in per_bag["decisions"]] == [component]
        assert (fleet / "bags" / f"{name}_analysis" / "summary.json").is_file()  # next to the bag, as alone
        assert report["components"][component][per_bag["decisions"][0]["class"]]["count"] == 1
    md = (tmp_path / "report" / "fleet.md").read_text()
    assert "2 of 4 bags analysed on 2 worker(s)" in md and "## Bags that could not be read" in md
    out = capsys.readouterr().out
    assert "broken: not analysed:" in out and "2 of 4 bags analysed" in out


def test_the_fleet_plot_is_written(tmp_path):
    summary = {"bag": "b1", "span_s": 3.0, "speed_x_real_time": 10.0, "damage": "", "ground_truth": True,
               "decisions": [{"component": "coil3", "class": "coil_break", "isolated_at": 2.2}],
               "false_decisions": [], "faults": [{"component": "coil3", "isolated": True, "classified": True,
                                                  "decided_class": "coil_break", "isolation_delay": 1.0}]}
    report = fleet_report([summary, {"bag": "b2", "error": "no topic /actuator/measurements"}], [],
                          {"workers": 2, "scheduler": "local", "wall_s": 1.0})
    written = write_report(report, tmp_path)
    assert [p.name for p in written] == ["fleet.md", "fleet.json", "fleet.png"] and written[2].stat().st_size > 1000
    assert report.data["components"]["coil3"]["coil_break"]["delay_median_s"] == 1.0


def test_a_suite_on_the_engine_gives_the_serial_results(serial):
    distributed = run_suite(expand(SUITE), jobs=2)
    assert [outcome(o) for o in distributed] == list(serial.values())  # the same runs, in the suite's order


def test_a_worker_killed_mid_suite_loses_no_run_and_repeats_none(serial):
    specs = expand(SUITE)
    done: list[str] = []
    killed: list[int] = []
    lost: list[int] = []
    with Engine(workers=2) as engine:
        pids = engine.worker_pids()
        assert len(pids) == 2

        def on_done(_k, o) -> None:
            done.append(o.spec.label)
            if len(done) == len(specs):  # the tasks still known: how many lost a worker while running
                lost.append(engine.client.run_on_scheduler(
                    lambda dask_scheduler: sum(ts.suspicious for ts in dask_scheduler.tasks.values())))
            if not killed:  # the first run is back: the other worker is inside a run now
                busy = [addr for addr, keys in engine.client.processing().items() if keys]
                victim = pids[busy[0]] if busy else next(iter(pids.values()))
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        from fdi_fusion.suite import run_one
        results = engine.map(run_one, specs, [s.label for s in specs], on_done)
        assert killed and killed[0] not in engine.worker_pids().values()  # a new worker took its place
    # the runs the killed worker held (the one it was in, and one queued behind it: the scheduler
    # gives a worker slightly more than its thread) were run again elsewhere
    assert len(lost) == 1 and lost[0] >= 1
    assert sorted(done) == sorted(serial) and len(done) == len(specs)  # every run once
    assert {o.spec.label: outcome(o) for o in results} == serial


def test_an_unreachable_scheduler_is_a_clear_error():
    with pytest.raises(EngineError, match=r"cannot reach the scheduler tcp://127\.0\.0\.1:9"):
        Engine("tcp://127.0.0.1:9", connect_timeout=2.0)
    with pytest.raises(EngineError, match="workers must be >= 1"):
        Engine(workers=0)


def soak_slice(seconds: float = 30.0) -> dict:
    """The soak suite cut to some 2 minutes of data: its mixed profile, its two drifts and its
    first two faults, each run ``seconds`` long with the fault 10 s before the end."""
    suite = yaml.safe_load(SOAK.read_text())
    s = copy.deepcopy(suite)
    s["name"] = "soak_slice"
    s["duration"], s["onset"] = seconds, seconds - 10.0
    s["profiles"] = {"mixed": suite["profiles"]["mixed"]}
    s["faults"] = suite["faults"][:2]
    s["healthy"]["duration"] = seconds
    for entries in s["healthy"]["drifts"].values():
        for e in entries:
            e["duration"] = e["duration"] * seconds / suite["healthy"]["duration"]
    return s


def test_a_slice_of_the_soak_suite_runs_on_the_engine_and_decides_only_the_faults(tmp_path, capsys):
    path = tmp_path / "soak_slice.yaml"
    path.write_text(yaml.safe_dump(soak_slice()))
    rc = fdi_evaluate.main([str(path), "--jobs", "2", "--out", str(tmp_path / "out")])
    assert rc == 0, capsys.readouterr()  # the soak's threshold: no false decision
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    assert res["indices"]["healthy_hours"] * 3600 == pytest.approx(60.0)
    assert res["indices"]["healthy_false_decisions"] == 0
    faults = [r for run in res["runs"] for r in run["results"]]
    assert [(r["kind"], r["component"], r["classified"]) for r in faults] == [
        ("sensor_bias", "spool_sensor1", True), ("coil_short", "coil2", True)]
    assert all(not run["false_decisions"] for run in res["runs"])
    assert "a local cluster of 2 workers" in (tmp_path / "out" / "indices.md").read_text()


def test_a_suite_runs_on_a_running_cluster_given_by_its_address(serial):
    """--scheduler: the engine joins a cluster it did not start (here a local one) and leaves it running."""
    from distributed import LocalCluster
    specs = expand(SUITE)[:2]
    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None) as cluster:
        remote = run_suite(specs, scheduler=cluster.scheduler_address)
        assert len(cluster.workers) == 1  # still up for its other users
    assert [outcome(o) for o in remote] == [serial[s.label] for s in specs]
