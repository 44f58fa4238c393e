"""fdi_evaluate's core: suite expansion (with clear errors) and the indices of a tiny suite."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from actuator_sim.scenario import from_mapping
from fdi_fusion.fusion import Decision
from fdi_fusion.scoring import TrueFault, score
from fdi_fusion.suite import SuiteError, check_thresholds, expand, indices, only_kinds, run_suite
from fdi_fusion.tools import fdi_evaluate

TINY = {"name": "tiny", "duration": 3.0, "onset": 1.5, "seeds": [9],
        "profiles": {"pilot": {"type": "pilot", "amplitude": 0.01}},
        "faults": [{"kind": "coil_short", "lanes": [2], "magnitudes": [0.5]}],
        "healthy": {"duration": 4.0},
        "thresholds": {"class_accuracy": 1.0, "false_alarms_per_hour": 0.0}}


def test_expansion_multiplies_lanes_magnitudes_ramps_profiles_and_seeds():
    suite = dict(TINY, seeds=[1, 2], faults=[{"kind": "sensor_bias", "lanes": [1, 2], "magnitudes": [0.2, 0.5],
                                              "ramps": [0.0, 1.0]}])
    specs = expand(suite)
    assert len(specs) == 2 * 2 * 2 * 2 + 2  # + one healthy run per profile and seed
    ramped = [s for s in specs if "ramp" in s.label]
    assert ramped and all(s.scenario["faults"][0]["ramp"] == 1.0 for s in ramped)


def test_onsets_expand_with_the_same_time_after_each_onset():
    suite = dict(TINY, healthy=None, faults=[{"kind": "sensor_bias", "magnitudes": [0.5], "onsets": [1.5, 4.0]}])
    early, late = expand(suite)
    assert early.label == "sensor_bias lane 1 0.5 at 1.5 s pilot seed 9" and late.label.endswith("at 4 s pilot seed 9")
    assert late.scenario["faults"][0]["onset"] == 4.0
    assert late.scenario["duration"] - 4.0 == early.scenario["duration"] - 1.5 == 1.5


MULTI = [{"name": "bias then short", "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 0.5, "onset": 1.5},
                                                 {"kind": "coil_short", "lane": 2, "magnitude": 0.5, "onset": 3.0}]}]


def test_multi_fault_entries_expand_to_one_run_per_profile_and_seed():
    specs = expand(dict(TINY, seeds=[1, 2], faults=[], healthy=None, multi_faults=MULTI))
    assert [s.label for s in specs] == ["multi bias then short pilot seed 1", "multi bias then short pilot seed 2"]
    assert all(s.multi and not s.healthy and len(s.scenario["faults"]) == 2 for s in specs)
    assert specs[0].scenario["duration"] == 3.0 + 1.5  # the last onset and the suite's time after an onset


def test_only_kinds_keeps_those_entries_the_multi_runs_made_of_them_and_the_healthy_runs():
    suite = dict(TINY, faults=[{"kind": "coil_short", "lanes": [2], "magnitudes": [0.5]},
                               {"kind": "sensor_bias", "lanes": [1, 3], "magnitudes": [0.5]}],
                 multi_faults=MULTI + [{"name": "two biases", "faults": [
                     {"kind": "sensor_bias", "lane": 1, "magnitude": 0.5, "onset": 1.5},
                     {"kind": "sensor_bias", "lane": 2, "magnitude": 0.2, "onset": 3.0}]}])
    whole = {s.label for s in expand(suite)}
    sub = expand(only_kinds(suite, ["sensor_bias"]))
    assert {s.label for s in sub} <= whole  # the whole suite's labels: comparable run by run
    assert [s.label for s in sub] == ["sensor_bias lane 1 0.5 pilot seed 9", "sensor_bias lane 3 0.5 pilot seed 9",
                                      "multi two biases pilot seed 9", "healthy pilot seed 9"]
    assert suite["faults"][0]["kind"] == "coil_short"  # the suite itself is left as it was
    with pytest.raises(SuiteError, match="unknown fault kind"):
        only_kinds(suite, ["sensor_bias", "bogus"])
    with pytest.raises(SuiteError, match=r"no fault entry of kind\(s\) \['damping'\]"):
        only_kinds(suite, ["damping"])


def test_fdi_evaluate_refuses_a_kind_the_suite_lacks_before_any_run(tmp_path, capsys):
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(TINY))
    assert fdi_evaluate.main([str(path), "--jobs", "1", "--kinds", "damping", "--out", str(tmp_path / "o")]) == 2
    assert "no fault entry of kind(s) ['damping']" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("multi,message", [
    ([{"faults": [{"kind": "coil_short", "lane": 2, "onset": 2.0}]}], "two faults or more"),
    ([{"faults": [{"kind": "coil_short", "lane": 2, "onset": 2.0},
                  {"kind": "coil_resistance", "lane": 2, "magnitude": 0.5, "onset": 3.0}]}],
     "two faults of one component"),
    ([{"faults": [{"kind": "coil_short", "lane": 2, "onset": 2.0}, {"kind": "sensor_bias", "lane": 1}]}],
     r"multi_faults\[0\].faults\[1\]: must be a mapping with a kind and an onset"),
    ([{"faults": MULTI[0]["faults"], "seeds": [1]}], "unknown key"),
    ([{"faults": [{"kind": "coil_short", "lane": 2, "onset": 2.0, "magnitude": 1.5},
                  {"kind": "sensor_bias", "lane": 1, "onset": 1.0, "magnitude": 0.5}]}], "magnitude"),
])
def test_bad_multi_fault_entries_are_refused_with_the_entry_named(multi, message):
    with pytest.raises(SuiteError, match=message):
        expand(dict(TINY, multi_faults=multi))


def test_a_multi_fault_run_scores_each_fault_from_its_own_onset():
    """An LVDT 1 bias at 1.5 s, then a coil 2 short at 3 s: both decided, each delay from its own
    onset, the short beside the delay of a short alone; no decision on another component. Before
    the residue rule (fdi_fusion.rules.explained) the short was never decided: the bias's
    U-independent residual forbade its row. Its delay (0.54 s, alone 0.17 s) is the DDV filter's
    settling after the restart without LVDT 1 (ekf_settle 1 s from the bias's decision; 2.05 s
    when it was 3 s)."""
    suite = dict(TINY, duration=5.0, healthy=None, multi_faults=MULTI)
    ix = indices(run_suite(expand(suite), jobs=1))
    m = ix["multi"]
    assert m["runs"] == 1 and m["wrong_decisions"] == 0
    first, second = m["faults"]
    assert (first["component"], first["order"], second["component"], second["order"]) == (
        "spool_sensor1", 1, "coil2", 2)
    assert first["classified"] and second["classified"] and m["later_class_accuracy"] == 1.0
    assert 0.0 < first["isolation_delay"] < 0.1 and 0.0 < second["isolation_delay"] < 3.0
    assert second["alone_delay_median_s"] == ix["per_kind"]["coil_short"]["delay_median_s"]
    assert ix["per_kind"]["coil_short"]["runs"] == 1  # the multi run stays out of the single-fault indices
    assert check_thresholds(ix, {"multi_class_accuracy": 1.0}) == []


@pytest.mark.parametrize("change,message", [
    ({"faults": [{"kind": "coil_melt", "magnitudes": [1]}]}, "unknown fault kind 'coil_melt'"),
    ({"faults": [{"kind": "coil_short", "magnitude": [1]}]}, "unknown key"),
    ({"faults": [{"kind": "coil_short", "magnitudes": [1.5]}]}, "magnitude"),
    ({"faults": [{"kind": "coil_short", "magnitudes": [0.5], "profiles": ["sweep"]}]}, "no profile 'sweep'"),
    ({"scheme": "magic"}, "scheme"),
    ({"speed": 3}, "unknown key"),
    ({"faults": [], "healthy": None}, "no runs"),
    ({"thresholds": {"accuracy": 1}}, "thresholds"),
])
def test_bad_suites_are_refused_with_the_entry_named(change, message):
    with pytest.raises(SuiteError, match=message):
        expand(dict(TINY, **change))


DRIFTS = {"uniform": [{"kind": "coil_temperature", "delta_kelvin": 40, "duration": 60, "coils": [1, 2, 3, 4]}],
          "coils_1_2": [{"kind": "coil_temperature", "delta_kelvin": 40, "duration": 30, "coils": [1, 2]}]}


def test_healthy_runs_with_named_drifts_one_per_profile_seed_and_drift():
    suite = dict(TINY, seeds=[1, 2], faults=[], healthy={"duration": 60.0, "drifts": DRIFTS})
    specs = expand(suite)
    assert [s.label for s in specs] == [f"healthy pilot drift {d} seed {k}" for k in (1, 2) for d in DRIFTS]
    assert all(s.healthy and s.scenario["duration"] == 60.0 for s in specs)
    assert specs[1].scenario["drifts"] == DRIFTS["coils_1_2"]
    assert from_mapping(specs[1].scenario).drifts[0].coils == (1, 2)  # the simulator heats those coils


@pytest.mark.parametrize("healthy,message", [
    ({"duration": 10.0, "drifts": {"hot": [{"kind": "coil_cooling"}]}}, "healthy pilot drift hot seed 9: drifts"),
    ({"duration": 10.0, "drifts": [DRIFTS["uniform"]]}, "healthy.drifts: must map a name"),
    ({"duration": 10.0, "drift": {}}, "healthy: unknown key"),
])
def test_bad_healthy_sections_are_refused_with_the_entry_named(healthy, message):
    with pytest.raises(SuiteError, match=message):
        expand(dict(TINY, healthy=healthy))


def test_a_tiny_suite_scores_a_coil_short_and_a_healthy_run():
    outcomes = run_suite(expand(TINY), jobs=1)
    ix = indices(outcomes)
    short = ix["per_kind"]["coil_short"]
    assert short["runs"] == 1 and short["class_accuracy"] == 1.0 and 0.0 < short["delay_median_s"] < 0.5
    assert ix["healthy_false_decisions"] == 0 and ix["false_alarms_per_hour"] == 0.0
    assert ix["table3"]["coil_short"]["category"] == "plant"
    assert check_thresholds(ix, TINY["thresholds"]) == []
    assert check_thresholds(ix, {"false_alarms_per_hour": -1.0})  # a limit that cannot be met is reported


SUITES = sorted((Path(__file__).resolve().parents[2] / "src" / "fdi_fusion" / "suites").glob("*.yaml"))


@pytest.mark.parametrize("path", SUITES, ids=lambda p: p.name)
def test_every_suite_of_the_package_expands(path):
    """ci.yaml, full.yaml, healthy_2h.yaml ...: valid before anyone spends an hour on them."""
    specs = expand(yaml.safe_load(path.read_text()))
    assert specs and len({s.label for s in specs}) == len(specs)  # every run named once
    if path.name == "healthy_2h.yaml":
        assert all(s.healthy for s in specs) and sum(s.scenario["duration"] for s in specs) >= 2 * 3600


def test_a_provisional_class_locates_the_fault_and_the_class_delay_is_reported_apart():
    """The component's delay counts from the first decision on it, the class's from the first
    naming of the final class; a decision left with its class unresolved is isolated, never
    class-right."""
    fault = TrueFault("sensor_scale", 2, 2.0, 0.1)

    def decision(cls: str, isolated: float, classified: float) -> Decision:
        return Decision("spool_sensor2", cls, 0.1, "1", 0.8, isolated, isolated, "parity", "", (), 3,
                        classified_at=classified)

    (r,), false = score([fault], {"spool_sensor2": decision("sensor_scale", 2.067, 4.08)}, {},
                        [(2.067, "spool_sensor2", "spool_sensor_unresolved"), (4.08, "spool_sensor2", "sensor_scale")])
    assert r.isolated and r.classified and not false
    assert r.isolation_delay == pytest.approx(0.067) and r.classification_delay == pytest.approx(2.08)
    (r,), _ = score([fault], {"spool_sensor2": decision("spool_sensor_unresolved", 2.067, 2.067)}, {},
                    [(2.067, "spool_sensor2", "spool_sensor_unresolved")])
    assert r.isolated and not r.classified and r.isolation_delay == pytest.approx(0.067)
    assert r.classification_delay != r.classification_delay  # NaN: no right class named
