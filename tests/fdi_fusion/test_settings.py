"""The nodes' parameters reach the offline pipeline (fdi_fusion.settings): code default < the
package config < a ROS 2 parameter file, with unknown names and bad values refused by name."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fdi_fusion.pipeline import Pipeline
from fdi_fusion.settings import graph_settings

SETTINGS = Path(__file__).resolve().parents[1] / "integration" / "graph_settings.yaml"  # the live test's


def test_a_parameter_file_reaches_every_core_of_the_pipeline():
    default = Pipeline()
    pipe = Pipeline(graph=graph_settings(SETTINGS))
    assert pipe.schedule.period_ns == 40_000_000 and default.schedule.period_ns == 20_000_000
    assert pipe.bank.filters["ddv"].tuning.update_every == 4
    assert pipe.bank.filters["ddv"].tuning.state_substeps == default.bank.filters["ddv"].tuning.state_substeps == 2
    assert pipe.gen.options.forgetting["primary"] == 0.985 and pipe.gen.options.forgetting["secondary"] == 0.96
    assert np.allclose(pipe.gen.mean_limit, 1.2 * default.gen.mean_limit)
    assert pipe.core.options.isolation_delay == 0.08 and default.core.options.isolation_delay == 0.05
    assert pipe.core.options.evidence.coil_high == 1.25 and pipe.core.options.ekf_warmup["cyl1"] == 2.5
    assert pipe.core.options.ekf_warmup["ddv"] == default.core.options.ekf_warmup["ddv"]
    assert pipe.coupling.delay_ns == 300_000_000 and pipe.coupling.join_ns == 70_000_000


def test_command_line_style_overrides_win_over_the_file():
    g = graph_settings(SETTINGS, {"fusion_node": {"scheme": "comparison"}})
    assert g.fusion["scheme"] == "comparison" and g.fusion["decision.fusion.isolation_delay"] == 0.08


@pytest.mark.parametrize("body, reason", [
    ("parity_node:\n  ros__parameters:\n    threshold_scle: 2.0\n", "unknown parameter.*parity_node: threshold_scle"),
    ("fusion_node:\n  ros__parameters:\n    coupling_delay: -1.0\n", "coupling_delay: -1.0 outside"),
    ("ekf_node:\n  ros__parameters:\n    publish_rate: fast\n", "publish_rate: expected float"),
    ("fusion_node:\n  ros__parameters:\n    scheme: best\n", "scheme: 'best' is not one of"),
    ("- just a list\n", "maps node names"),
    ("fusion_node: [unclosed\n", "cannot read the parameter file"),
])
def test_bad_parameter_files_are_refused_with_the_reason(tmp_path, body, reason):
    f = tmp_path / "bad.yaml"
    f.write_text(body)
    with pytest.raises(ValueError, match=reason):
        graph_settings(f)


def test_a_missing_parameter_file_is_named(tmp_path):
    with pytest.raises(ValueError, match=r"nothere\.yaml: cannot read"):
        graph_settings(tmp_path / "nothere.yaml")
