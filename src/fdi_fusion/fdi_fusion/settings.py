"""fusion_node's parameters (ROS-free), and the parameters of the whole graph for offline runs.

:func:`graph_settings` resolves what ekf_node, parity_node and fusion_node would run with (code
default < each package's ``config/`` file < a user's ``--params-file``), so the offline pipeline
(``fdi_analyze --params-file``, ``fdi_evaluate``) runs with the settings of the live run whose
recording it analyses.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from actuator_ekf import settings as ekf_settings
from actuator_parity import settings as parity_settings
from actuator_sim.channels import EKF_FILTERS
from actuator_sim.param_spec import Param, config_defaults, read_params_file, resolve

from . import decision_config
from .coupling import DEFAULT_DELAY, DEFAULT_EKF_JOIN, Coupling, time_of_stamp
from .evidence import EvidenceOptions
from .fusion import SCHEMES, FusionCore, FusionOptions

NODE_NAME = "fusion_node"
CONFIG = ("fdi_fusion", "fusion.yaml")

PARAMS = [
    Param("scheme", "adaptive", "Coupling scheme: none, comparison or adaptive (paper section 5)",
          read_only=True, choices=SCHEMES),
    Param("stale_after", 1.0, "Seconds without input after which a source is reported stale", 0.1, 60.0),
    Param("model_update_interval", 0.2, "Minimum seconds between two parity models (adaptive)", 0.05, 3600.0,
          read_only=True),
    Param("coupling_delay", DEFAULT_DELAY, "Sample time (s) from the sample a coupling output (gating, EKF restart, "
          "parity model) is computed at to the sample it takes effect at in ekf_node and parity_node: longer than "
          "the graph's lag behind the actuator, so that it takes effect at the same sample live and offline",
          0.0, 10.0, read_only=True),
    Param("ekf_join", DEFAULT_EKF_JOIN, "Sample time (s) after its stamp an EKF frame joins the residual stream "
          "(longer than ekf_node's lag behind parity_node; residual frames wait for a late EKF frame)",
          0.0, 1.0, read_only=True),
    Param("reorder_wait", 0.5, "Wall seconds a residual frame waits at most for an EKF frame before it is used "
          "anyway (ekf_node stopped or is far behind)", 0.01, 10.0, read_only=True),
    Param("parity_wait", 2.0, "Wall seconds EKF frames wait at most for the residual stream before they go on "
          "without it (parity_node stopped: the EKF alone decides once the parity space is stale)",
          0.1, 60.0, read_only=True),
    Param("parity_every", 1, "Use every N-th residual frame", 1, 100, read_only=True),
    Param("batch_period", 0.001, "The data flow takes its queued frames at most every this many seconds "
          "(0 = at each arrival): each wake-up costs some 30 us of CPU, each period adds up to its length to "
          "the decision latency", 0.0, 0.1, read_only=True),
    Param("wired_timeout", 10.0, "/fdi/decisions is published once every input and output of the coupling loop "
          "has matched, or this many seconds after start (the unmatched ones named in a warning)",
          0.0, 600.0, read_only=True),
    Param("log_symptoms", False, "Log the set of active symptoms whenever it changes (diagnosis of the diagnosis)"),
]


def _decision_params() -> list[Param]:
    """Every number of the decision configuration (config/decision.yaml) as a read-only
    parameter ``decision.<section>.<name>`` (``.<filter>`` for the per-filter ones), its default
    the file's value and its range fdi_fusion.decision_config's: a user's --params-file or
    ``-p decision.fusion.isolation_delay:=0.08`` changes it live and offline alike."""
    out = []
    values = decision_config.packaged()
    for section, numbers in decision_config.SPEC.items():
        for name, number in numbers.items():
            value = values[section][name]
            for f, v in (value.items() if number.per_filter else [("", value)]):
                pname = f"decision.{section}.{name}" + (f".{f}" if f else "")
                out.append(Param(pname, v, f"{section}.{name}{' of ' + f if f else ''} ({number.unit}); the "
                                 "reason for its default is in config/decision.yaml", number.low, number.high,
                                 read_only=True))
    return out


PARAMS += _decision_params()


def decision_values(v: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The decision configuration of parameter values ``v`` (the decision.* parameters),
    checked as a whole (ValueError with the reason: an even median length, say)."""
    out: dict[str, dict[str, Any]] = {}
    for section, numbers in decision_config.SPEC.items():
        out[section] = {}
        for name, number in numbers.items():
            key = f"decision.{section}.{name}"
            value = {f: v[f"{key}.{f}"] for f in EKF_FILTERS} if number.per_filter else v[key]
            out[section][name] = number.check(f"parameter {key}", value)
    return out


def fusion_options(v: dict[str, Any]) -> FusionOptions:
    d = decision_values(v)
    return FusionOptions(scheme=v["scheme"], stale_after=v["stale_after"],
                         model_update_interval=v["model_update_interval"],
                         evidence=EvidenceOptions(**d["evidence"]), **d["fusion"])


def coupling(core: FusionCore, v: dict[str, Any], clock: Callable[[], float] | None = None,
             time_of: Callable[[int], float] = time_of_stamp) -> Coupling:
    """The coupling core of fusion_node for parameter values ``v``."""
    kwargs = {} if clock is None else {"clock": clock}
    return Coupling(core, delay=v["coupling_delay"], ekf_join=v["ekf_join"], parity_every=v["parity_every"],
                    reorder_wait=v["reorder_wait"], parity_wait=v["parity_wait"], time_of=time_of, **kwargs)


@dataclass
class GraphSettings:
    """The parameter values of the three diagnosis nodes (name -> value, as each declares them)."""

    ekf: dict[str, Any]
    parity: dict[str, Any]
    fusion: dict[str, Any]
    source: str = "defaults"  # where the values beyond the package configs came from


def graph_settings(params_file: str | Path | None = None,
                   overrides: dict[str, dict[str, Any]] | None = None) -> GraphSettings:
    """What ekf_node, parity_node and fusion_node run with: code default < the package's config
    file < ``params_file`` (ROS 2 format) < ``overrides`` (node name -> {parameter: value}).
    ValueError names the node and parameter of an unknown name or invalid value."""
    overrides = overrides or {}
    values = []
    for node, params, config in ((ekf_settings.NODE_NAME, ekf_settings.PARAMS, ekf_settings.CONFIG),
                                 (parity_settings.NODE_NAME, parity_settings.PARAMS, parity_settings.CONFIG),
                                 (NODE_NAME, PARAMS, CONFIG)):
        names = {p.name for p in params}
        layers = [config_defaults(*config, node)]
        if params_file is not None:
            # as rclpy: a name under /** that this node does not declare is not for it; a name
            # under the node's own section that it does not declare is an error
            shared = read_params_file(params_file, "", wildcard=True)
            layers.append({k: v for k, v in shared.items() if k in names})
            layers.append(read_params_file(params_file, node, wildcard=False))
        layers.append(overrides.get(node, {}))
        values.append(resolve(params, *layers, node_name=node))
    unknown = sorted(set(overrides) - {ekf_settings.NODE_NAME, parity_settings.NODE_NAME, NODE_NAME})
    if unknown:
        raise ValueError(f"overrides for unknown node(s): {', '.join(unknown)}")
    return GraphSettings(*values, source=str(params_file) if params_file else "defaults")
