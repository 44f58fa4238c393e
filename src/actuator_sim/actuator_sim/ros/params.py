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
from rclpy.parameter import Parameter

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


def declare(node, params: list[Param], defaults: dict[str, Any]) -> dict[str, Any]:
    """Declare all parameters (YAML value over code default) and return their current values.

    Raises ValueError naming the parameter when a start-up value (YAML or command line) has the
    wrong type, is out of range or is not one of the choices. An integer given for a double
    parameter (``-p duration:=10``) is taken as a double.
    """
    overrides = getattr(node, "_parameter_overrides", {})
    values = {}
    for p in params:
        value = defaults.get(p.name, p.default)
        if isinstance(p.default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if isinstance(p.default, list) and p.default and isinstance(p.default[0], float) and isinstance(value, list):
            value = [float(x) for x in value]
        o = overrides.get(p.name)
        if o is not None and isinstance(p.default, list) and o.type_ == Parameter.Type.NOT_SET:
            # ``-p filters:=[]``: rclpy cannot type an empty list and passes None, which failed
            # with a TypeError deep in the node
            raise ValueError(f"parameter {p.name}: an empty list was given, which ROS 2 cannot type; give at "
                             f"least one value (default: {p.default})")
        if isinstance(p.default, float) and o is not None and o.type_ == Parameter.Type.INTEGER:
            overrides[p.name] = Parameter(p.name, Parameter.Type.DOUBLE, float(o.value))
        try:
            values[p.name] = node.declare_parameter(p.name, value, descriptor(p, value)).value
        except (InvalidParameterValueException, InvalidParameterTypeException) as e:
            raise ValueError(f"parameter {p.name}: {e}") from None
        reason = check(p, values[p.name])
        if reason:
            raise ValueError(f"parameter {reason}")
    refused, warned = ros_args.unknown_overrides(node, ros_args.PARAMS_FILES)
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
