"""The offline tools: simulate (scenario -> bag) and bag_summary; the node config files."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from actuator_sim.bag_io import read_frames, topic_counts
from actuator_sim.channels import MEASUREMENT_CHANNELS, MEASUREMENT_INDEX
from actuator_sim.fault_params import FAULT_PARAMS
from actuator_sim.faults import FAULT_KINDS
from actuator_sim.tools import bag_summary, simulate

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = """
name: tool_test
duration: 1.0
seed: 5
profile: {type: sine, amplitude: 0.003, frequency: 2.0}
faults:
  - {kind: sensor_bias, lane: 2, magnitude: 0.8, onset: 0.5}
"""


def test_simulate_writes_every_sample_and_the_ground_truth(tmp_path, capsys):
    sc = tmp_path / "s.yaml"
    sc.write_text(SCENARIO)
    out = tmp_path / "bag"
    assert simulate.main(["--scenario", str(sc), "--out", str(out), "--quiet"]) == 0
    assert "x real time" in capsys.readouterr().out
    counts = topic_counts(out)
    assert counts["/actuator/measurements"][1] == 1000
    assert counts["/actuator/ground_truth"][1] == 100
    frames = list(read_frames(out, "/actuator/measurements"))
    assert tuple(frames[0].names) == tuple(MEASUREMENT_CHANNELS)
    assert np.all(np.diff([f.stamp_ns for f in frames]) == 1_000_000)
    ys = np.array([f.values for f in frames])[:, MEASUREMENT_INDEX["yS1"]:MEASUREMENT_INDEX["yS1"] + 4]
    dev = ys[:, 1] - np.median(ys[:, [0, 2, 3]], axis=1)
    assert abs(dev[:450].mean()) < 0.02 and dev[550:].mean() == pytest.approx(0.8, abs=0.03)
    s = bag_summary.summarize(str(out))
    assert s["measurements"]["gaps"] == 0 and s["measurements"]["rate_hz"] == pytest.approx(1000.0)
    assert s["faults"]["fault.sensor_bias.2"]["first_s"] == pytest.approx(0.5)
    # the same scenario gives the same bag contents (seeded)
    out2 = tmp_path / "bag2"
    simulate.main(["--scenario", str(sc), "--out", str(out2), "--quiet"])
    again = np.array([f.values for f in read_frames(out2, "/actuator/measurements")])
    assert np.array_equal(again, np.array([f.values for f in frames]))


def test_simulate_refuses_bad_input_with_a_message(tmp_path, capsys):
    sc = tmp_path / "s.yaml"
    sc.write_text("duration: 1\nfaults: [{kind: coil_short, lane: 1, magnitude: 3}]\n")
    assert simulate.main(["--scenario", str(sc), "--out", str(tmp_path / "b"), "--quiet"]) == 2
    assert "faults[0].magnitude: coil_short accepts [0, 0.95]" in capsys.readouterr().err
    good = tmp_path / "g.yaml"
    good.write_text("duration: 0.01\n")
    (tmp_path / "exists").mkdir()
    assert simulate.main(["--scenario", str(good), "--out", str(tmp_path / "exists"), "--quiet"]) == 2
    assert "already exists" in capsys.readouterr().err
    assert bag_summary.main([str(tmp_path / "nothing")]) == 2


def test_committed_sample_bag_matches_its_scenario():
    bag = ROOT / "bags/sample_faults"
    counts = topic_counts(bag)
    assert counts["/actuator/measurements"][1] == 4000
    s = bag_summary.summarize(str(bag))
    assert set(s["faults"]) == {"fault.sensor_bias.1", "fault.coil_break.3"}


def test_sim_config_file_declares_known_parameters_within_their_ranges():
    from actuator_sim.nodes.sim_node import PARAM_BY_NAME  # rclpy message types only, no ROS graph
    cfg = yaml.safe_load((ROOT / "src/actuator_sim/config/sim.yaml").read_text())["/**"]["ros__parameters"]
    assert set(cfg) == set(PARAM_BY_NAME)
    for name, value in cfg.items():
        p = PARAM_BY_NAME[name]
        assert type(value) is type(p.default), name
        if p.low is not None:
            assert p.low <= value <= p.high, name
    # every fault kind can be injected at run time, on every lane
    kinds = {fp.kind for fp in FAULT_PARAMS.values()}
    assert kinds == set(FAULT_KINDS)
    assert sum(1 for fp in FAULT_PARAMS.values() if fp.kind == "coil_short") == 4
