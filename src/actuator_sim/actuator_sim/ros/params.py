"""Declaring node parameters with descriptors and ranges, defaults from the package's config YAML.

Used by every node of the project (the other packages import it): the YAML file under
``share/<pkg>/config/`` holds the values, the node's code holds the descriptors (type, range,
description, read-only). Values given on the command line (``--ros-args -p`` or
``--params-file``) override both. Out-of-range values set at run time are refused by rclpy with
the range in the reason; :func:`check` adds the project's own checks, and a name the node does
not declare is refused (:mod:`actuator_sim.ros.args`).
"""

from __future__ import annotations

import difflib
import math
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

from ..param_spec import Param, check, config_defaults
from . import args as ros_args

__all__ = ["Param", "check", "config_defaults", "declare", "descriptor"]


def descriptor(p: Param, value: Any) -> ParameterDescriptor:
    d = ParameterDescriptor(description=p.description, read_only=p.read_only)
    if p.choices:
        d.additional_constraints = "one of: " + ", ".join(p.choices)
    if p.low is not None or p.high is not None:
        lo = -math.inf if p.low is None else p.low
        hi = math.inf if p.high is None else p.high
        if isinstance(value, bool):
            pass
        elif isinstance(value, int):
            d.integer_range = [IntegerRange(from_value=int(max(lo, -2**63)), to_value=int(min(hi, 2**63 - 1)), step=0)]
        elif isinstance(value, float):
            d.floating_point_range = [FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)]
    return d


def typed(p: Param, value: Any) -> Any:
    """``value`` in the type of ``p``'s default (an integer for a double is taken as a double);
    ValueError naming the parameter, its type and its default when it cannot be."""
    default = p.default

    def kind(v: Any) -> str:
        return {bool: "a bool", int: "an integer", float: "a double", str: "a string"}.get(type(v), type(v).__name__)

    if isinstance(default, list):
        if value == []:
            # rclpy cannot type an empty list (``-p filters:=[]`` failed with a TypeError deep in the node)
            raise ValueError(f"parameter {p.name}: an empty list was given, which ROS 2 cannot type; give at "
                             f"least one value (default: {default})")
        if not isinstance(value, list):
            raise ValueError(f"parameter {p.name}: expected a list like {default}, got {value!r}")
        if default and isinstance(default[0], float):
            return [typed(Param(p.name, default[0], p.description), v) for v in value]
        return value
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if default is not None and type(value) is not type(default):
        raise ValueError(f"parameter {p.name}: expected {kind(default)} (default {default!r}), "
                         f"got {kind(value)} {value!r}")
    return value


def declare(node, params: list[Param], defaults: dict[str, Any], argv: list[str] | None = None) -> dict[str, Any]:
    """Declare all parameters and return their current values: the command line's value
    (:func:`actuator_sim.ros.args.given_parameters` of ``argv``, default the running node's)
    over the YAML value (``defaults``) over the code default.

    Raises ValueError naming the parameter when a start-up value has the wrong type, is out of
    range or is not one of the choices. An integer given for a double parameter (``-p
    duration:=10``) is taken as a double.
    """
    argv = ros_args.COMMAND_LINE if argv is None else argv
    given = ros_args.given_parameters(argv, node.get_name())
    values = {}
    for p in params:
        value = typed(p, given[p.name]) if p.name in given else typed(p, defaults.get(p.name, p.default))
        try:  # the value resolved here, so rclpy's own (private) copy of the overrides is not used
            values[p.name] = node.declare_parameter(p.name, value, descriptor(p, value), ignore_override=True).value
        except (InvalidParameterValueException, InvalidParameterTypeException) as e:
            raise ValueError(f"parameter {p.name}: {e}") from None
        reason = check(p, values[p.name])
        if reason:
            raise ValueError(f"parameter {reason}")
    refused, warned = ros_args.unknown_overrides(node, list(given), ros_args.params_files(argv))
    if warned:
        node.get_logger().warning(f"parameter(s) of the /** section that {node.get_name()} does not have, "
                                  f"ignored: {', '.join(warned)}")
    if refused:
        known = [p.name for p in params]

        def named(n: str) -> str:
            close = difflib.get_close_matches(n, known, n=1)
            return f"{n} (did you mean {close[0]}?)" if close else n

        raise ValueError(f"unknown parameter(s) {', '.join(map(named, refused))}; `ros2 param list "
                         f"/{node.get_name()}` shows the {len(known)} the node has")
    return values
