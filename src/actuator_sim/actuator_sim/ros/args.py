"""The checks of a node's command line that rclpy leaves to tracebacks or to silence.

:func:`actuator_sim.ros.main.run` calls them: a ``--params-file`` that cannot be read, is not
UTF-8 or is not a ROS 2 parameter file, and a malformed ``--ros-args`` rule (``-p rate:=``), end
the node with one line and exit code 2 instead of a traceback; after the node declared its
parameters, a name given with ``-p`` or in the node's own section of a parameter file that the
node does not have is refused the same way (:func:`actuator_sim.ros.params.declare`, before the
node starts anything) (rclpy would ignore it: a typo would silently leave
the default). Names in a file's ``/**`` section are shared by every node, so one a node does not
have is only warned about.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from ..param_spec import read_params_file

COMMAND_LINE: list[str] = []  # the running node's argv (set by ros_main.run), for given_parameters


def ros_rules(argv: Sequence[str]) -> list[tuple[str, str]]:
    """The ``--params-file`` paths and ``-p``/``--param`` rules of the ``--ros-args`` sections of
    ``argv``, in command-line order: ``("params_file", path)``, ``("param", "name:=value")``."""
    rules, in_ros = [], False
    args = list(argv)
    for k, a in enumerate(args):
        if a == "--ros-args":
            in_ros = True
        elif a == "--":
            in_ros = False
        elif in_ros and k + 1 < len(args) and a in ("--params-file", "-p", "--param"):
            rules.append(("params_file" if a == "--params-file" else "param", args[k + 1]))
    return rules


def params_files(argv: Sequence[str]) -> list[str]:
    """The ``--params-file`` paths of the ``--ros-args`` sections of ``argv``."""
    return [arg for kind, arg in ros_rules(argv) if kind == "params_file"]


def rule_value(text: str) -> Any:
    """The value of a ``-p name:=value`` rule, typed as rcl types it: YAML (``10`` an integer,
    ``10.0`` a double, ``true`` a bool, ``[1.0, 2.0]`` a list), and a number YAML 1.1 leaves a
    string (``1e3``) a double, as rcl's ``strtod`` reads it."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def given_parameters(argv: Sequence[str], node_name: str) -> dict[str, Any]:
    """The values the command line gives node ``node_name``: each ``--params-file``'s ``/**``,
    ``<node>`` and ``/<node>`` sections and each ``-p`` rule (``name:=value``, or
    ``<node>:name:=value`` for one node), in command-line order, a later one winning — what rcl
    resolves, read with public means (rclpy keeps its result in a private attribute). The nodes
    of the project run without a namespace; the offline tools read the same sections
    (:func:`actuator_sim.param_spec.read_params_file`)."""
    out: dict[str, Any] = {}
    for kind, arg in ros_rules(argv):
        if kind == "params_file":
            out.update(read_params_file(arg, node_name))
            continue
        lhs, _, text = arg.partition(":=")
        node, sep, name = lhs.rpartition(":")
        if not sep or node.lstrip("/") == node_name:
            out[name] = rule_value(text)
    return out


def check_params_file(path: str) -> str | None:
    """Why ``path`` is not a readable ROS 2 parameter file (None if it is one)."""
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8")
    except FileNotFoundError:
        return f"--params-file {path}: no such file"
    except IsADirectoryError:
        return f"--params-file {path}: is a directory"
    except PermissionError:
        return f"--params-file {path}: not readable (permission denied)"
    except UnicodeDecodeError as e:
        return f"--params-file {path}: not UTF-8 text ({e.reason} at byte {e.start})"
    except OSError as e:
        return f"--params-file {path}: cannot be read ({e.strerror})"
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        return f"--params-file {path}: not valid YAML ({str(e).splitlines()[0]})"
    if not isinstance(data, dict) or not data:
        return f"--params-file {path}: not a parameter file (expected node names, each with ros__parameters)"
    for node, section in data.items():
        if not isinstance(section, dict) or not isinstance(section.get("ros__parameters"), dict):
            return f"--params-file {path}: section {node!r} has no ros__parameters mapping"
    return None


def wildcard_names(files: Sequence[str]) -> set[str]:
    """Parameter names of the ``/**`` sections of ``files`` (flattened with dots, as rclpy does)."""
    names: set[str] = set()

    def flat(d: dict, prefix: str = "") -> None:
        for k, v in d.items():
            if isinstance(v, dict):
                flat(v, f"{prefix}{k}.")
            else:
                names.add(f"{prefix}{k}")

    for f in files:
        try:
            data = yaml.safe_load(Path(f).read_text(encoding="utf-8")) or {}
        except (OSError, UnicodeDecodeError, yaml.YAMLError):
            continue
        section = data.get("/**") if isinstance(data, dict) else None
        if isinstance(section, dict) and isinstance(section.get("ros__parameters"), dict):
            flat(section["ros__parameters"])
    return names


def unknown_overrides(node, given: Sequence[str], files: Sequence[str]) -> tuple[list[str], list[str]]:
    """(refused, warned): the names ``given`` to ``node`` (``-p``, parameter files) it did not
    declare; refused unless they come only from a ``/**`` section."""
    unknown = sorted(n for n in set(given) if not node.has_parameter(n))
    shared = wildcard_names(files)
    return [n for n in unknown if n not in shared], [n for n in unknown if n in shared]
