"""Every config file a node names exists and names only parameters the node declares, each
with a value of the declared type (issue 13): a missing file silently left the code's defaults
(bag_recorder.yaml, sim_monitor.yaml), and a stale name in a file would be refused at start."""

import importlib
from pathlib import Path

import pytest

from actuator_sim.param_spec import read_params_file
from actuator_sim.ros.params import typed

SRC = Path(__file__).resolve().parents[2] / "src"
NODES = [  # (module with PARAMS, package, config file, node name)
    ("actuator_sim.nodes.sim_node", "actuator_sim", "sim.yaml", "sim_node"),
    ("actuator_sim.nodes.replay_node", "actuator_sim", "replay.yaml", "replay_node"),
    ("actuator_sim.nodes.bag_recorder", "actuator_sim", "bag_recorder.yaml", "bag_recorder"),
    ("actuator_sim.nodes.sim_monitor", "actuator_sim", "sim_monitor.yaml", "sim_monitor"),
    ("actuator_ekf.settings", "actuator_ekf", "ekf.yaml", "ekf_node"),
    ("actuator_parity.settings", "actuator_parity", "parity.yaml", "parity_node"),
    ("fdi_fusion.settings", "fdi_fusion", "fusion.yaml", "fusion_node"),
]


@pytest.mark.parametrize("module, package, filename, node", NODES, ids=[n[3] for n in NODES])
def test_each_nodes_config_file_exists_and_matches_its_parameters(module, package, filename, node):
    path = SRC / package / "config" / filename
    assert path.is_file(), f"{path} is missing"
    values = read_params_file(path, node)
    params = {p.name: p for p in importlib.import_module(module).PARAMS}
    unknown = sorted(set(values) - set(params))
    assert not unknown, f"{filename} names parameters {node} does not have: {unknown}"
    for name, value in values.items():
        typed(params[name], value)  # ValueError with the name when the type is wrong
