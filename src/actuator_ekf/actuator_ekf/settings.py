"""ekf_node's parameters (ROS-free) and the filter bank they describe.

One definition for the node (which declares them) and the offline pipeline (which resolves the
same values from the same files, :func:`actuator_sim.param_spec.resolve`): the filters, their
tunings and cycles, the estimate rate.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from actuator_sim import ddv
from actuator_sim.coupling_horizon import HORIZON_WAIT_PARAM
from actuator_sim.param_spec import Param

from .estimator import Tuning
from .filters import FILTERS, FilterBank
from .tuning import UPDATE_EVERY, cylinder_tuning, ddv_tuning

NODE_NAME = "ekf_node"
CONFIG = ("actuator_ekf", "ekf.yaml")


def _tuning_params(prefix: str, t: Tuning, update_every: int) -> list[Param]:
    return [
        Param(f"{prefix}.process_sd", t.process_sd.tolist(), "Process noise sd per dynamic state (per sqrt(s))",
              read_only=True),
        Param(f"{prefix}.parameter_sd", t.parameter_sd.tolist(), "Random-walk sd per parameter (per sqrt(s)), eq. 7",
              read_only=True),
        Param(f"{prefix}.measurement_sd", t.measurement_sd.tolist(), "Measurement noise sd per output",
              read_only=True),
        Param(f"{prefix}.initial_sd", t.initial_sd.tolist(), "Initial sd per state (P0)", read_only=True),
        Param(f"{prefix}.t_para", t.t_para, "T_para of eq. 8-9 (s): how long missing excitation is tolerated",
              0.01, 1e5, read_only=True),
        Param(f"{prefix}.update_every", update_every, "Covariance step and measurement update every N samples "
              "(state: every sample); the paper's DSP cycle was 5 ms (DDV) and 2 ms (cylinder)", 1, 100,
              read_only=True),
    ]


PARAMS = [
    Param("filters", list(FILTERS), "Filters to run (ddv, cyl1, cyl2)", read_only=True),
    Param("sample_rate", 1000.0, "Nominal measurement rate (Hz)", 10.0, 20000.0, read_only=True),
    Param("publish_rate", 50.0, "Rate of the estimate topics (Hz of sample time)",
          0.1, 1000.0, read_only=True),
    Param("batch_period", 0.01, "The data flow takes its queued measurements at most every this many seconds "
          "(0 = at each arrival; one wake-up per batch instead of per sample)", 0.0, 1.0, read_only=True),
    HORIZON_WAIT_PARAM,
    *_tuning_params("ddv", ddv_tuning(), UPDATE_EVERY["ddv"]),
    Param("ddv.transient_hold", ddv_tuning().transient_hold, "DDV parameter updates pause this long (s) after a "
          f"fast transient: a coil voltage jumping by more than {ddv.FAST_VOLTAGE_JUMP:g} V between samples, the "
          f"spool faster than {ddv.FAST_SPOOL_SPEED:g} m/s (0 = never)", 0.0, 1.0, read_only=True),
    *_tuning_params("cylinder", cylinder_tuning(), UPDATE_EVERY["cylinder"]),
    Param("gap_hold", ddv_tuning().gap_hold, "Every filter's parameter updates pause this long (s) from a sample "
          "that came over a gap in the measurements (the inputs held across it are not the plant's; 0 = never)",
          0.0, 1.0, read_only=True),
]


def _tuning(v: dict, prefix: str, base: Tuning) -> Tuning:
    """``base`` with the values of the ``<prefix>.*`` parameters (ValueError naming a bad one)."""
    arrays = {}
    for key, ref in (("process_sd", base.process_sd), ("parameter_sd", base.parameter_sd),
                     ("measurement_sd", base.measurement_sd), ("initial_sd", base.initial_sd)):
        a = np.asarray(v[f"{prefix}.{key}"], dtype=float)
        if a.shape != ref.shape:
            raise ValueError(f"parameter {prefix}.{key}: needs {ref.size} values, got {a.size}")
        if not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise ValueError(f"parameter {prefix}.{key}: every value must be finite and > 0, got {a.tolist()}")
        arrays[key] = a
    # the fields without a parameter (state_substeps, NIS test, max_gap, max_step) keep the default
    # tuning's values: ekf_node once built a bare Tuning and ran its DDV filter with one state
    # substep where the offline pipeline ran two
    return dataclasses.replace(base, **arrays, t_para=v[f"{prefix}.t_para"], update_every=v[f"{prefix}.update_every"])


def tunings(v: dict[str, Any]) -> dict[str, Tuning]:
    """The tuning of each filter for parameter values ``v`` (ValueError naming a bad one)."""
    out = {"ddv": dataclasses.replace(_tuning(v, "ddv", ddv_tuning()), transient_hold=v["ddv.transient_hold"],
                                      gap_hold=v["gap_hold"])}
    out["cyl1"] = out["cyl2"] = dataclasses.replace(_tuning(v, "cylinder", cylinder_tuning()), gap_hold=v["gap_hold"])
    return out


def build(v: dict[str, Any], implementation: str = "compiled") -> FilterBank:
    """The filter bank of ekf_node for parameter values ``v``."""
    return FilterBank(v["filters"], 1.0 / v["sample_rate"], tunings(v), implementation=implementation)

