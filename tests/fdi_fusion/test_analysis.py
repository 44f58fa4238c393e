"""fdi_analyze's core on recorded bags: the same decisions as the offline harness, the score
against the ground truth, and bad bags refused (or analysed up to the damage) with a reason."""

from __future__ import annotations

import os
import shutil

import pytest
import yaml

from actuator_sim.bag_io import TYPESTORE, BagError, BagWriter
from actuator_sim.channels import TOPIC_GROUND_TRUTH, TOPIC_MEASUREMENTS
from actuator_sim.tools.simulate import run as simulate
from fdi_fusion.analysis import analyze_bag, markdown, summary
from fdi_fusion.offline import run_scenario
from fdi_fusion.tools import fdi_analyze

SCENARIO = {"name": "analysis_test", "duration": 3.0, "seed": 9, "profile": {"type": "pilot", "amplitude": 0.01},
            "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 0.5, "onset": 1.5}]}


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    d = tmp_path_factory.mktemp("bags")
    path = d / "scenario.yaml"
    path.write_text(yaml.safe_dump(SCENARIO))
    simulate(str(path), str(d / "bias"), progress=False)
    return d / "bias"


def test_a_bag_gives_the_decisions_of_the_offline_harness_and_is_scored(bag):
    a = analyze_bag(bag)
    run = run_scenario(SCENARIO)
    assert a.samples == 3000 and not a.damage
    assert a.timeline == run.timeline  # same pipeline, same stamps: the same decisions at the same times
    assert [c for _, c, _ in a.timeline] == ["spool_sensor1"]
    (r,) = a.results
    assert r.kind == "sensor_bias" and r.isolated and r.classified
    assert 0.0 <= r.isolation_delay < 0.2 and r.magnitude_error < 0.05
    assert a.false_decisions == []
    s = summary(a)
    assert s["decisions"][0]["component"] == "spool_sensor1" and s["faults"][0]["classified"]
    assert "| sensor_bias lane 1 (0.5) | 1.500 | spool_sensor1 | yes |" in markdown(a)
    assert len(a.traces.estimates["ddv"]) == 150 and a.traces.residual_ratio["set_of_models.lane2"]


def test_cli_writes_the_summary_and_the_plots(bag, tmp_path, capsys):
    assert fdi_analyze.main([str(bag), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    for f in ("summary.json", "summary.md", "estimates.png", "residuals.png"):
        assert (tmp_path / "out" / f).stat().st_size > 0
    assert "spool_sensor1" in capsys.readouterr().out


def test_missing_and_non_bag_paths_are_refused_with_the_reason(tmp_path, capsys):
    with pytest.raises(BagError, match="no such bag"):
        analyze_bag(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match="not a rosbag2 directory"):
        analyze_bag(tmp_path / "empty")
    assert fdi_analyze.main([str(tmp_path / "nothing")]) == 2
    assert "no such bag" in capsys.readouterr().err


def test_a_bag_without_measurements_or_with_the_wrong_type_is_refused(tmp_path):
    with BagWriter(tmp_path / "truth_only") as w:
        w.add_topic(TOPIC_GROUND_TRUTH, "sensor_msgs/msg/JointState")
        w.write_frame(TOPIC_GROUND_TRUTH, 0, ["ddv.coil_resistance_1"], [10.0])
    with pytest.raises(BagError, match=f"no topic {TOPIC_MEASUREMENTS}"):
        analyze_bag(tmp_path / "truth_only")
    with BagWriter(tmp_path / "wrong_type") as w:
        w.add_topic(TOPIC_MEASUREMENTS, "std_msgs/msg/Float64")
        msg = TYPESTORE.types["std_msgs/msg/Float64"](data=1.0)
        w.write(TOPIC_MEASUREMENTS, 0, TYPESTORE.serialize_cdr(msg, "std_msgs/msg/Float64"))
    with pytest.raises(BagError, match="has type std_msgs/msg/Float64, expected sensor_msgs/msg/JointState"):
        analyze_bag(tmp_path / "wrong_type")


def test_a_truncated_bag_is_analysed_up_to_the_damage(bag, tmp_path):
    cut = tmp_path / "cut"
    shutil.copytree(bag, cut)
    (mcap,) = cut.glob("*.mcap")
    os.truncate(mcap, int(mcap.stat().st_size * 0.7))
    a = analyze_bag(cut)
    assert "storage damaged" in a.damage and "cut off" in a.damage
    assert 1800 < a.samples < 3000  # the readable part, which still holds the bias from 1.5 s
    assert [c for _, c, _ in a.timeline] == ["spool_sensor1"]
    assert "Damaged bag" in markdown(a)


def test_a_storage_file_that_is_not_mcap_at_all_is_refused(bag, tmp_path):
    junk = tmp_path / "junk"
    shutil.copytree(bag, junk)
    (mcap,) = junk.glob("*.mcap")
    mcap.write_bytes(b"\0" * 4096)
    with pytest.raises(BagError, match="bad magic"):
        analyze_bag(junk)
