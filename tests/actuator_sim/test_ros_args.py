"""A node's command line: unreadable or malformed parameter files, malformed --ros-args, unknown
and untypeable parameters end the node with one line and exit code 2 (issue 13, point 7)."""

from __future__ import annotations

import os

import pytest

rclpy = pytest.importorskip("rclpy")

from actuator_sim.param_spec import Param  # noqa: E402
from actuator_sim.ros import args as ros_args  # noqa: E402
from actuator_sim.ros import main as ros_main  # noqa: E402
from actuator_sim.ros.params import declare  # noqa: E402
from actuator_sim.scenario import ScenarioError, from_mapping, load  # noqa: E402

PARAMS = [Param("batch_period", 0.001, "s", 1e-4, 1.0), Param("filters", ["ddv", "cyl1"], "filters")]


def test_params_files_are_taken_from_the_ros_args_sections():
    argv = ["node", "--params-file", "not_ros.yaml", "--ros-args", "-p", "a:=1", "--params-file", "a.yaml",
            "--", "--ros-args", "--params-file", "b.yaml"]
    assert ros_args.params_files(argv) == ["a.yaml", "b.yaml"]


@pytest.mark.parametrize("content, reason", [
    (None, "no such file"), (b"\xff\xfe: 1\n", "not UTF-8"), (b"a: [1, 2\n", "not valid YAML"),
    (b"just a scalar\n", "not a parameter file"), (b"ekf_node: {threshold: 1}\n", "no ros__parameters"),
])
def test_a_bad_parameter_file_is_refused_with_the_reason(tmp_path, content, reason):
    path = tmp_path / "p.yaml"
    if content is not None:
        path.write_bytes(content)
    assert reason in ros_args.check_params_file(str(path))
    assert "is a directory" in ros_args.check_params_file(str(tmp_path))


def test_a_good_parameter_file_passes_and_its_wildcard_names_are_known(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("/**:\n  ros__parameters: {sample_rate: 1000.0, group: {x: 1}}\n"
                    "ekf_node:\n  ros__parameters: {batch_period: 0.002}\n")
    assert ros_args.check_params_file(str(path)) is None
    assert ros_args.wildcard_names([str(path)]) == {"sample_rate", "group.x"}


def _declare(args: list[str], defaults: dict | None = None):
    """Declare PARAMS on a node started with ``--ros-args *args`` (as ros_main.run starts one)."""
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    argv = ["test", "--ros-args", *args]
    context = rclpy.Context()
    rclpy.init(args=argv, context=context, domain_id=150 + os.getpid() % 50)
    node = rclpy.create_node("args_test", context=context)
    try:
        return declare(node, PARAMS, defaults or {}, argv=argv)
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)


def test_an_unknown_parameter_is_refused_naming_the_closest_one():
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) batch_periode \(did you mean batch_period\?\)"):
        _declare(["-p", "batch_periode:=0.002"])
    assert _declare(["-p", "batch_period:=0.002"])["batch_period"] == 0.002


def test_a_wildcard_name_a_node_does_not_have_is_not_refused(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("/**:\n  ros__parameters: {sample_rate: 1000.0}\n")
    assert _declare(["--params-file", str(path)])["filters"] == ["ddv", "cyl1"]


def test_the_command_line_is_resolved_as_rcl_does_in_order_a_later_value_winning(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("/**:\n  ros__parameters: {batch_period: 0.003}\n"
                    "args_test:\n  ros__parameters: {filters: [ddv]}\n"
                    "other_node:\n  ros__parameters: {batch_period: 0.5}\n")
    got = _declare(["-p", "batch_period:=0.002", "--params-file", str(path)], defaults={"batch_period": 0.01})
    assert got == {"batch_period": 0.003, "filters": ["ddv"]}  # the file came after the rule
    got = _declare(["--params-file", str(path), "-p", "batch_period:=0.002", "-p", "other_node:filters:=[cyl2]"])
    assert got == {"batch_period": 0.002, "filters": ["ddv"]}  # another node's rule is not ours
    assert _declare(["-p", "args_test:batch_period:=1e-3"])["batch_period"] == 0.001  # rcl's strtod: a double
    assert _declare([], defaults={"batch_period": 0.05}) == {"batch_period": 0.05, "filters": ["ddv", "cyl1"]}


def test_an_integer_for_a_double_is_a_double_and_a_wrong_type_is_refused_with_the_default():
    assert _declare(["-p", "batch_period:=1"])["batch_period"] == 1.0
    with pytest.raises(ValueError, match=r"batch_period: expected a double \(default 0.001\), got a string 'fast'"):
        _declare(["-p", "batch_period:=fast"])
    with pytest.raises(ValueError, match=r"filters: expected a list like \['ddv', 'cyl1'\], got 'ddv'"):
        _declare(["-p", "filters:=ddv"])
    with pytest.raises(ValueError, match=r"batch_period: .*2"):  # out of range: rclpy's reason
        _declare(["-p", "batch_period:=2.0"])


def test_an_empty_list_is_refused_with_the_default_shown():
    with pytest.raises(ValueError, match=r"filters: an empty list .*default: \['ddv', 'cyl1'\]"):
        _declare(["-p", "filters:=[]"])


def test_run_ends_a_node_with_a_malformed_rule_or_file_with_exit_code_2(tmp_path, capfd):
    def factory():
        raise AssertionError("the node must not be built")

    assert ros_main.run("args_test", factory, argv=["x", "--ros-args", "-p", "rate:="]) == 2
    assert "invalid --ros-args: Couldn't parse parameter override rule: '-p rate:='" in capfd.readouterr().err
    assert ros_main.run("args_test", factory, argv=["x", "--ros-args", "--params-file", str(tmp_path / "no")]) == 2
    assert "no such file" in capfd.readouterr().err


def test_a_scenario_that_is_not_utf8_or_whose_fault_never_acts_is_refused(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_bytes(b"name: \xff\n")
    with pytest.raises(ScenarioError, match="not UTF-8"):
        load(path)
    with pytest.raises(ScenarioError, match=r"faults\[0\].onset: 5 s is not before the end"):
        from_mapping({"duration": 1.0, "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 0.5, "onset": 5.0}]})
