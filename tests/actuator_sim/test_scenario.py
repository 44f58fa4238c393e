"""Scenario files: the committed ones load; invalid ones are refused naming the field."""

from pathlib import Path

import pytest
import yaml

from actuator_sim.scenario import ScenarioError, from_mapping, load

SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "src/actuator_sim/scenarios").glob("*.yaml"))


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_committed_scenarios_load(path):
    sc = load(path)
    assert sc.samples == round(sc.duration * sc.rate) > 0


def test_full_example_from_the_docs():
    sc = from_mapping(yaml.safe_load("""
        name: doc_example
        duration: 20.0
        rate: 1000
        seed: 1
        profile:
          - {type: pilot, duration: 10, amplitude: 0.01, bandwidth: 2.0, mean_interval: 0.6}
          - {type: hold, duration: 10, value: 0.0}
        faults:
          - {kind: sensor_bias, lane: 1, magnitude: 0.5, onset: 5.0, ramp: 0.0, duration: 1.0}
          - {kind: coil_resistance, lane: all, magnitude: 0.1, onset: 2.0}
          - {kind: coil_break, lane: 3, onset: 8.0}
        drifts:
          - {kind: coil_temperature, delta_kelvin: 40, onset: 0, duration: 60, coils: [1, 2, 3, 4]}
        parameters:
          ddv: {coulomb_friction: 6.0}
          cylinder2: {inner_leakage: 2.0e-13}
    """))
    assert [f.kind for f in sc.faults] == ["sensor_bias", "coil_resistance", "coil_break"]
    assert sc.faults[1].lane == 0 and sc.faults[2].magnitude == 1.0
    assert sc.parameters.ddv[13] == 6.0
    assert sc.parameters.cylinders[1][0] == 2e-13 and sc.parameters.cylinders[0][0] == 1e-13


@pytest.mark.parametrize("data,message", [
    ({"duration": -1}, r"duration: -1 outside"),
    ({"rate": "fast"}, "rate: must be a number"),
    ({"seed": 1.5}, "seed: must be an integer"),
    ({"durations": 3}, r"unknown top-level field\(s\) \['durations'\]"),
    ({"profile": {"type": "random"}}, r"profile\[0\].type: unknown profile type 'random'"),
    ({"profile": [{"type": "step", "amplitude": 0.5}]}, r"profile\[0\].amplitude: 0.5 m exceeds the ram stroke"),
    ({"profile": [{"type": "sine", "freq": 2}]}, r"unknown field\(s\) \['freq'\]"),
    ({"faults": [{"kind": "coil_short", "lane": 9, "magnitude": 0.5}]}, r"faults\[0\].lane: coil_short has lanes 1..4"),
    ({"faults": [{"kind": "leak", "magnitude": 2}]}, r"faults\[0\].kind: unknown fault kind 'leak'"),
    ({"faults": [{"kind": "sensor_bias", "lane": 1}]}, r"faults\[0\].magnitude: required"),
    ({"faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 1, "when": 3}]}, r"faults\[0\]: unknown field"),
    ({"drifts": [{"kind": "coil_temperature", "delta_kelvin": 400}]}, r"drifts\[0\].delta_kelvin: must be within"),
    ({"parameters": {"ddv": {"coil_resistance_1": -3}}}, r"parameters.ddv: ddv.coil_resistance_1 = -3 ohm is outside"),
    ({"parameters": {"ddv": {"resistance": 3}}}, r"parameters.ddv.resistance: unknown parameter"),
    ({"parameters": {"valve": {}}}, r"parameters: unknown group"),
    ([1, 2], "scenario must be a mapping"),
])
def test_invalid_scenarios_name_the_field(data, message):
    with pytest.raises(ScenarioError, match=message):
        from_mapping(data)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ScenarioError, match="does not exist"):
        load(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("duration: [1,\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load(bad)
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("duration: 2\nfaults: [{kind: coil_short, lane: 1, magnitude: 2}]\n")
    with pytest.raises(ScenarioError, match=r"wrong.yaml: faults\[0\].magnitude"):
        load(wrong)
