"""The set of filters the EKF node runs, fed from measurement frames (ROS-free).

``FilterBank`` takes whole measurement frames (channel names + values), routes them to the DDV
filter and to one cylinder filter per hydraulic system, applies the gating of the fusion stage
(sensor validity, parameter-update enable) and produces named estimate frames. The offline
analysis of issue 6 drives the same class.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from actuator_sim.parameters import COILS

from .estimator import Excitation, ParameterEKF, Tuning
from .frames import FrameMap
from .models import CylinderFilterModel, DdvFilterModel
from .tuning import cylinder_tuning, ddv_tuning

FILTERS = ("ddv", "cyl1", "cyl2")


class FilterBank:
    def __init__(self, filters: Sequence[str] = FILTERS, dt: float = 1e-3,
                 tunings: dict[str, Tuning] | None = None, implementation: str = "compiled") -> None:
        """``implementation``: ``compiled`` (numba kernels) or ``numpy`` (the reference), see
        :class:`~actuator_ekf.estimator.ParameterEKF`."""
        unknown = set(filters) - set(FILTERS)
        if unknown or not filters:
            raise ValueError(f"filters: choose among {', '.join(FILTERS)}, got {list(filters)}")
        tunings = tunings or {}
        self.filters: dict[str, ParameterEKF] = {}
        for name in filters:
            if name == "ddv":
                self.filters[name] = ParameterEKF(DdvFilterModel(), tunings.get(name, ddv_tuning()), dt,
                                                  implementation=implementation)
            else:
                self.filters[name] = ParameterEKF(CylinderFilterModel(), tunings.get(name, cylinder_tuning()), dt,
                                                  implementation=implementation)
        self.excitation = {name: Excitation(1.0) for name in self.filters}
        self.frame: FrameMap | None = None
        self.sensor_valid = np.ones(2 * COILS, dtype=bool)  # i1..i4, yS1..yS4
        self.stamp_ns: int | None = None

    def set_gating(self, names: Sequence[str], values: Sequence[float]) -> None:
        """Apply a /fdi/ekf_gating frame: ``sensor_valid.<channel>`` and ``parameter_update.<filter>``."""
        for n, v in zip(names, values):
            if n.startswith("sensor_valid."):
                ch = n.split(".", 1)[1]
                order = [f"i{j}" for j in range(1, COILS + 1)] + [f"yS{j}" for j in range(1, COILS + 1)]
                if ch in order:
                    self.sensor_valid[order.index(ch)] = v >= 0.5
            elif n.startswith("parameter_update."):
                f = self.filters.get(n.split(".", 1)[1])
                if f is not None:
                    f.parameters_enabled = v >= 0.5
        if "ddv" in self.filters:
            self.filters["ddv"].output_valid = self.sensor_valid.copy()

    def process(self, stamp_ns: int, names: Sequence[str], values: np.ndarray) -> bool:
        """Feed one measurement frame to every filter. Raises ValueError for a frame without the
        contract's channels (the caller counts and reports it)."""
        if self.frame is None or tuple(names) != self.frame.names:
            self.frame = FrameMap(names)
        fm = self.frame
        dt = 1e-3 if self.stamp_ns is None else max((stamp_ns - self.stamp_ns) * 1e-9, 0.0)
        used = False
        spool = None
        for name, f in self.filters.items():
            if name == "ddv":
                z, u = fm.ddv(values)
                self.excitation[name].update((float(u[0]) + float(u[1]) + float(u[2]) + float(u[3])) / 4.0, dt)
            else:
                if spool is None:
                    spool = fm.spool_position(values, self.sensor_valid[COILS:])
                z, u = fm.cylinder(values, int(name[-1]), spool)
                self.excitation[name].update(spool, dt)
            used |= f.step(stamp_ns, z, u)
        if used:
            self.stamp_ns = stamp_ns
        return used

    def reset(self, reason: str) -> None:
        for f in self.filters.values():
            f.reset(reason)

    def estimates(self, name: str) -> tuple[list[str], list[float]]:
        """Named estimate frame of one filter: states, their sd, parameter support, NIS, health."""
        f = self.filters[name]
        names = list(f.model.state_names)
        x, sd = f.x, f.sd
        out_n = names + [f"{n}.sd" for n in names] + [f"{n}.support" for n in names[f.nd:]]
        out_v = list(x) + list(sd) + list(f.support())
        h = f.health
        extra = {"nis": f.nis, "nis_window_mean": h.nis_window_mean, "excitation": self.excitation[name].value,
                 "parameter_updates": float(f.parameters_enabled), "accepted": h.accepted,
                 "rejected_nonfinite": h.rejected_nonfinite, "dropped_stamps": h.dropped_stamps, "gaps": h.gaps,
                 "resets": h.resets}
        return out_n + list(extra), [float(v) for v in out_v + list(extra.values())]
