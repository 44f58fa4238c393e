"""The set of filters the EKF node runs, fed from measurement frames (ROS-free).

``FilterBank`` takes whole measurement frames (channel names + values), routes them to the DDV
filter and to one cylinder filter per hydraulic system, applies the gating of the fusion stage
(sensor validity, parameter-update enable) and produces named estimate frames. The offline
analysis of issue 6 drives the same class.

With ``implementation="compiled"`` one frame is one kernel call for all filters
(:func:`actuator_ekf.kernels.bank_process`: channel lookup, excitation, every filter's
:func:`~actuator_ekf.kernels.step`); Python only for a filter's (re)start or reset. With
``"numpy"`` the loop below runs, the reference.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from actuator_sim.channels import EKF_FILTERS
from actuator_sim.parameters import COILS

from . import kernels
from .estimator import Excitation, ParameterEKF, Tuning
from .frames import FrameMap
from .models import CylinderFilterModel, DdvFilterModel
from .tuning import cylinder_tuning, ddv_tuning

FILTERS = EKF_FILTERS  # the topic contract's filter names (actuator_sim.channels)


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
        self.compiled = implementation == "compiled"
        self._estimate_names: dict[str, tuple[str, ...]] = {}  # estimates(): one names tuple per filter
        # the compiled process's state (kernels.B_*): the filters' slots, the bank's stamp, the
        # frame's channel indices, the excitations
        self._bi = np.zeros(kernels.B_INTS, dtype=np.int64)
        self._bf = np.zeros(kernels.B_FLOATS)
        self.excitation = {}
        dummy = (np.zeros(1), np.zeros((1, 1)), np.zeros(1), np.zeros(1, dtype=np.int64))
        self._slots: list[tuple[int, str, ParameterEKF | None]] = []
        for slot, name in enumerate(FILTERS):
            if name in self.filters:
                self._bi[kernels.B_ACTIVE + slot] = 1
                self.excitation[name] = Excitation(1.0, self._bf[kernels.B_EXCITATION + 4 * slot:][:4])
            self._slots.append((slot, name, self.filters.get(name)))
        self.excitation = {name: self.excitation[name] for name in self.filters}  # the filters' order
        self._dummy = dummy
        self.frame: FrameMap | None = None
        self.sensor_valid = np.ones(2 * COILS, dtype=bool)  # i1..i4, yS1..yS4
        self.stamp_ns = None

    @property
    def stamp_ns(self) -> int | None:
        """Stamp of the last frame some filter took (None: none yet)."""
        return int(self._bi[kernels.B_STAMP]) if self._bi[kernels.B_HAS_STAMP] else None

    @stamp_ns.setter
    def stamp_ns(self, v: int | None) -> None:
        self._bi[kernels.B_HAS_STAMP] = v is not None
        self._bi[kernels.B_STAMP] = 0 if v is None else v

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
            self._bi[kernels.B_INDEX:] = self.frame.kernel_index
            self._bf[kernels.B_LVDT_SCALE] = self.frame.scale
        if not self.compiled:
            return self._process_numpy(stamp_ns, values)
        if values.__class__ is not np.ndarray or values.dtype != np.float64 or not values.flags.c_contiguous:
            values = np.ascontiguousarray(values, dtype=np.float64)
        if values.shape != (len(self.frame.names),):
            raise ValueError(f"measurement frame: {values.size} values for {len(self.frame.names)} channels")
        args = []
        for _, _, f in self._slots:
            args.extend(self._dummy if f is None else (f.ekf.x, f.ekf.P, f._kf, f._ki))
        r = kernels.bank_process(self._bf, self._bi, self.sensor_valid, stamp_ns, values, *args)
        if r == 1:
            return True
        if r == 0:
            return False
        if r == kernels.FALLBACK:
            return self._process_numpy(stamp_ns, values)
        fm = self.frame  # r == 2: some filter (re)starts or resets, in Python
        for slot, name, f in self._slots:
            code = int(self._bi[kernels.B_CODE + slot])
            if f is None or code in (kernels.OK, kernels.NONFINITE, kernels.DROPPED):
                continue
            z, u = (fm.ddv(values) if name == "ddv" else
                    fm.cylinder(values, int(name[-1]), fm.spool_position(values, self.sensor_valid[COILS:])))
            f._finish(code, stamp_ns, z, u)
        return True

    def _process_numpy(self, stamp_ns: int, values: np.ndarray) -> bool:
        """:meth:`process` in Python: the reference of kernels.bank_process (and its fallback)."""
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

    def estimates(self, name: str) -> tuple[tuple[str, ...], list[float]]:
        """Named estimate frame of one filter: states, their sd, parameter support, NIS, health.
        The names are one tuple per filter, the same object every frame: the consumers' layout
        caches (``ChannelCheck``, the frame serializers) key on it. A new list per frame made the
        fusion's input check work out the layout of every estimate frame again (10 % of the offline
        pipeline's time under cProfile, 2026-12-23; in `benchmarks/graph_benchmark.py
        --skip-live` the gain is within the noise: fdi_analyze 7.45x against 7.30x real time,
        medians of 6 runs alternated with the code before it)."""
        f = self.filters[name]
        h = f.health
        extra = {"nis": f.nis, "nis_window_mean": h.nis_window_mean, "excitation": self.excitation[name].value,
                 "parameter_updates": float(f.parameters_enabled), "accepted": h.accepted,
                 "rejected_nonfinite": h.rejected_nonfinite, "dropped_stamps": h.dropped_stamps, "gaps": h.gaps,
                 "resets": h.resets}
        names = self._estimate_names.get(name)
        if names is None:
            states = list(f.model.state_names)
            names = self._estimate_names[name] = tuple(
                states + [f"{n}.sd" for n in states] + [f"{n}.support" for n in states[f.nd:]] + list(extra))
        values = np.concatenate((f.x, f.sd, f.support(), np.fromiter(extra.values(), dtype=float))).tolist()
        return names, values
