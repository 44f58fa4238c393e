"""The decision configuration (fdi_fusion.decision_config, config/decision.yaml): one file holds
every decision number, the options and fusion_node's decision.* parameters take their defaults
from it, and a bad value is refused with the reason."""

from __future__ import annotations

import dataclasses

import pytest
import yaml

from actuator_sim.param_spec import config_path
from fdi_fusion import decision_config
from fdi_fusion.evidence import EvidenceOptions
from fdi_fusion.fusion import FusionOptions
from fdi_fusion.pipeline import Pipeline
from fdi_fusion.settings import PARAMS, graph_settings

PACKAGED = config_path(*decision_config.FILE)


def test_every_number_of_the_options_comes_from_the_file():
    values = decision_config.packaged()
    evidence = dataclasses.asdict(EvidenceOptions())
    assert evidence == values["evidence"]  # every field of EvidenceOptions, and nothing else
    fusion = FusionOptions()
    assert {k: getattr(fusion, k) for k in values["fusion"]} == values["fusion"]
    # a mapping is each option's own
    fusion.ekf_warmup["ddv"] = 99.0
    assert FusionOptions().ekf_warmup["ddv"] == values["fusion"]["ekf_warmup"]["ddv"]


def test_fusion_node_declares_each_number_with_the_files_default_and_range():
    params = {p.name: p for p in PARAMS}
    delay = params["decision.fusion.isolation_delay"]
    assert delay.default == 0.05 and delay.read_only
    assert params["decision.fusion.ekf_warmup.cyl2"].default == 3.0
    assert params["decision.evidence.nis_fast_frames"].default == 9
    assert (params["decision.evidence.coil_low"].low, params["decision.evidence.coil_low"].high) == (0.0, 1.0)
    assert "isolation_delay" not in params  # one place for each number


def test_a_decision_parameter_reaches_the_offline_pipeline():
    pipe = Pipeline(graph=graph_settings(overrides={"fusion_node": {"decision.evidence.coil_break": 3.0,
                                                                     "decision.fusion.ekf_warmup.ddv": 0.5}}))
    assert pipe.core.options.evidence.coil_break == 3.0 and pipe.core.options.ekf_warmup["ddv"] == 0.5
    # the tests themselves are built from it: the open-coil band of coil 1 is now 3 R0
    (test,) = [t for s, t in pipe.core.evidence.tests["ddv"] if str(s) == "E.R1.break"]
    assert test.high == pytest.approx(30.0)


@pytest.mark.parametrize("override, reason", [
    ({"decision.evidence.nis_fast_frames": 8}, "nis_fast_frames: must be odd"),
    ({"decision.fusion.isolation_delay": -0.1}, "isolation_delay: -0.1 outside"),
    ({"decision.evidence.coil_low": 1.5}, "coil_low: 1.5 outside"),
    ({"decision.fusion.isolation_dely": 0.1}, "unknown parameter.*decision.fusion.isolation_dely"),
])
def test_bad_decision_parameters_are_refused_with_the_reason(override, reason):
    with pytest.raises(ValueError, match=reason):
        Pipeline(graph=graph_settings(overrides={"fusion_node": override}))


@pytest.mark.parametrize("edit, reason", [
    (lambda d: d["evidence"].update(coil_hgh=1.3), "unknown name.*evidence: coil_hgh"),
    (lambda d: d["fusion"].pop("ekf_settle"), "fusion lacks ekf_settle"),
    (lambda d: d["fusion"]["ekf_warmup"].pop("cyl2"), r"ekf_warmup: expected a value for each filter"),
    (lambda d: d["evidence"].update(release="long"), "release: expected a number"),
    (lambda d: d.update(decisions={}), "unknown section"),
])
def test_a_bad_decision_file_is_refused_with_the_reason(tmp_path, edit, reason):
    data = yaml.safe_load(PACKAGED.read_text())
    edit(data)
    f = tmp_path / "decision.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=reason):
        decision_config.check_file(f)


def test_every_number_in_the_file_has_its_reason_beside_it():
    """Each name's line or the comment lines just above it say why the value is what it is."""
    lines = PACKAGED.read_text().splitlines()
    for section in decision_config.SPEC.values():
        for name in section:
            (k,) = [i for i, line in enumerate(lines) if line.strip().startswith(f"{name}:")]
            assert "#" in lines[k] or lines[k - 1].strip().startswith("#"), f"{name} has no reason"
