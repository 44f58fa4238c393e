"""Run-time fault injection through node parameters: names, types, ranges (ROS-free mapping).

One parameter per fault kind and lane, e.g. ``fault.sensor_bias.lane1`` (V),
``fault.coil_short.coil2`` (fraction of R lost), ``fault.inner_leakage.system1`` (factor),
``fault.valve_friction`` (factor). The neutral value (0, or 1 for factors, ``none`` / false for
hard faults and breaks) means "no fault". ``fault_ramp`` (s) makes faults set at run time
incipient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .faults import FAULT_KINDS

HARD_FAULT_VALUES = {"none": math.nan, "0V": 0.0, "+10V": 10.0, "-10V": -10.0}
_LANE_WORD = {"sensor_bias": "lane", "sensor_scale": "lane", "sensor_hard": "lane", "spool_sensor": "lane",
              "inner_leakage": "system", "edge_wear": "system"}


@dataclass(frozen=True)
class FaultParam:
    name: str
    kind: str
    lane: int
    default: float | bool | str

    def magnitude(self, value) -> float:
        """Fault magnitude in the kind's unit (NaN/neutral for no fault)."""
        if self.kind == "sensor_hard":
            return HARD_FAULT_VALUES[value]
        if self.kind == "coil_break":
            return 1.0 if value else 0.0
        return float(value)


def fault_params() -> list[FaultParam]:
    out = []
    for k in FAULT_KINDS.values():
        if k.name == "sensor_hard":
            default: float | bool | str = "none"
        elif k.name == "coil_break":
            default = False
        else:
            default = float(k.neutral)
        if k.lanes == 0:
            out.append(FaultParam(f"fault.{k.name}", k.name, 0, default))
        else:
            word = _LANE_WORD.get(k.name, "coil")
            out += [FaultParam(f"fault.{k.name}.{word}{j}", k.name, j, default) for j in range(1, k.lanes + 1)]
    return out


FAULT_PARAMS = {p.name: p for p in fault_params()}
