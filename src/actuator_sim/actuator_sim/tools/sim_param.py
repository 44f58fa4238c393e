"""sim_param: get, set and list parameters of a running node (``ros2 param`` for machines without it).

    sim_param set /sim_node fault.sensor_bias.lane1 0.5
    sim_param get /sim_node fault_ramp
    sim_param list /sim_node [prefix]

Values are parsed as YAML (``0.5``, ``true``, ``"+10V"``); an integer given for a double
parameter is converted. A refused value prints the node's reason and exits with code 1.
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
import yaml
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters

_FIELD = {ParameterType.PARAMETER_BOOL: "bool_value", ParameterType.PARAMETER_INTEGER: "integer_value",
          ParameterType.PARAMETER_DOUBLE: "double_value", ParameterType.PARAMETER_STRING: "string_value",
          ParameterType.PARAMETER_STRING_ARRAY: "string_array_value",
          ParameterType.PARAMETER_DOUBLE_ARRAY: "double_array_value",
          ParameterType.PARAMETER_INTEGER_ARRAY: "integer_array_value",
          ParameterType.PARAMETER_BOOL_ARRAY: "bool_array_value"}


def to_value(text: str, declared: int) -> ParameterValue:
    """Parse ``text`` for a parameter declared with type ``declared``; raises ValueError."""
    v = yaml.safe_load(text) if text.strip() else ""
    pv = ParameterValue(type=declared)
    if declared == ParameterType.PARAMETER_DOUBLE and isinstance(v, int) and not isinstance(v, bool):
        v = float(v)
    if declared == ParameterType.PARAMETER_STRING and not isinstance(v, str):
        v = text
    expected = {ParameterType.PARAMETER_BOOL: bool, ParameterType.PARAMETER_INTEGER: int,
                ParameterType.PARAMETER_DOUBLE: float, ParameterType.PARAMETER_STRING: str}.get(declared)
    if expected is not None and (type(v) is not expected):
        raise ValueError(f"value {text!r} is not a {expected.__name__} (the parameter's declared type)")
    if expected is None:
        if not isinstance(v, list):
            raise ValueError(f"value {text!r} is not a list")
    setattr(pv, _FIELD[declared], v)
    return pv


def from_value(pv: ParameterValue):
    f = _FIELD.get(pv.type)
    return None if f is None else getattr(pv, f)


# s before a request without an answer is sent again. Symptom: in a fresh clone's fusion graph
# test (2026-12-25, the machine loaded by the unit tests and the evaluation suite beside it) a
# describe_parameters call to sim_node found the service and got no answer in 20 s. Cause: a
# service reply is dropped when the server has not yet matched the client's reply reader (DDS
# discovery still running under load). Why resending is safe: describe, get, list and set of one
# parameter to one value are idempotent, and a stale request's answer is discarded
RESEND = 2.0


def call(node, srv_type, name: str, request, timeout: float):
    """The service ``name``'s answer to ``request`` (sent again every :data:`RESEND` s without
    one); TimeoutError (with the likely cause) when none comes within ``timeout``."""
    client = node.create_client(srv_type, name)
    if not client.wait_for_service(timeout_sec=timeout):
        raise TimeoutError(f"service {name} not available (is the node running? same ROS_DOMAIN_ID?)")
    deadline = time.monotonic() + timeout
    while True:
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=max(0.0, min(RESEND, deadline - time.monotonic())))
        if future.done():
            return future.result()
        client.remove_pending_request(future)
        if time.monotonic() >= deadline:
            raise TimeoutError(f"no answer from {name} within {timeout:g} s")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="sim_param", description=__doc__.split("\n\n")[0])
    ap.add_argument("--timeout", type=float, default=5.0)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("set")
    s.add_argument("node")
    s.add_argument("name")
    s.add_argument("value")
    g = sub.add_parser("get")
    g.add_argument("node")
    g.add_argument("name")
    ls = sub.add_parser("list")
    ls.add_argument("node")
    ls.add_argument("prefix", nargs="?", default="")
    a = ap.parse_args(argv)
    target = a.node if a.node.startswith("/") else "/" + a.node
    rclpy.init(args=None)
    node = rclpy.create_node("sim_param_cli")
    try:
        if a.cmd == "list":
            res = call(node, ListParameters, f"{target}/list_parameters", ListParameters.Request(), a.timeout)
            for n in sorted(res.result.names):
                if n.startswith(a.prefix):
                    print(n)
            return 0
        desc = call(node, DescribeParameters, f"{target}/describe_parameters",
                     DescribeParameters.Request(names=[a.name]), a.timeout)
        if not desc.descriptors or desc.descriptors[0].type == ParameterType.PARAMETER_NOT_SET:
            print(f"Parameter not set: {a.name} is not declared by {target}", file=sys.stderr)
            return 1
        if a.cmd == "get":
            res = call(node, GetParameters, f"{target}/get_parameters", GetParameters.Request(names=[a.name]),
                        a.timeout)
            print(from_value(res.values[0]))
            return 0
        try:
            pv = to_value(a.value, desc.descriptors[0].type)
        except ValueError as e:
            print(f"Setting parameter failed: {e}", file=sys.stderr)
            return 1
        res = call(node, SetParameters, f"{target}/set_parameters",
                    SetParameters.Request(parameters=[Parameter(name=a.name, value=pv)]), a.timeout)
        r = res.results[0]
        if r.successful:
            print("Set parameter successful")
            return 0
        print(f"Setting parameter failed: {r.reason}", file=sys.stderr)
        return 1
    except TimeoutError as e:
        print(f"sim_param: {e}", file=sys.stderr)
        return 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
