"""fdi_evaluate's core: suite expansion (with clear errors) and the indices of a tiny suite."""

from __future__ import annotations

import pytest

from fdi_fusion.suite import SuiteError, check_thresholds, expand, indices, run_suite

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


def test_a_tiny_suite_scores_a_coil_short_and_a_healthy_run():
    outcomes = run_suite(expand(TINY), jobs=1)
    ix = indices(outcomes)
    short = ix["per_kind"]["coil_short"]
    assert short["runs"] == 1 and short["class_accuracy"] == 1.0 and 0.0 < short["delay_median_s"] < 0.5
    assert ix["healthy_false_decisions"] == 0 and ix["false_alarms_per_hour"] == 0.0
    assert ix["table3"]["coil_short"]["category"] == "plant"
    assert check_thresholds(ix, TINY["thresholds"]) == []
    assert check_thresholds(ix, {"false_alarms_per_hour": -1.0})  # a limit that cannot be met is reported
