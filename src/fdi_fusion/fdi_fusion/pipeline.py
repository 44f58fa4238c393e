"""The EKF, parity and fusion cores chained per measurement sample, without ROS transport.

One definition of what the four-node graph does with a sample, for the offline harness
(simulated scenarios, :mod:`fdi_fusion.offline`), the bag analysis (``fdi_analyze``) and the
evaluation (``fdi_evaluate``): the parity generator on every sample and its residual frame to
the fusion core; the EKF filter bank at the paper's cycles (``actuator_ekf.tuning``, like
ekf_node) and its estimate frames to the fusion core every ``ekf_every`` samples (50 Hz, like
ekf_node's publish rate); then the coupling (scheme b): the gating frame to the filter bank, a
DDV filter restart when the gating changed, the parity model to the generator (voltages
corrected at once, re-design when far off, rate-limited like parity_node).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from actuator_ekf.filters import FILTERS, FilterBank
from actuator_ekf.tuning import paper_tunings
from actuator_parity.design import design
from actuator_parity.generator import COIL_RESISTANCES, ResidualGenerator, Sample, frame_names, frame_values
from actuator_parity.thresholds_io import default_thresholds_path, load
from actuator_sim.parameters import DDV

from .fusion import FusionCore, FusionOptions

EstimateHook = Callable[[float, str, dict[str, float]], None]  # (sample time s, filter, estimate frame)
ResidualHook = Callable[[float, Sample], None]


@dataclass
class PipelineOptions:
    ekf_every: int = 20  # samples between two EKF estimate frames (ekf_node publish_rate 50 Hz at 1 kHz)
    parity_every: int = 1  # samples between two residual frames fed to the fusion core
    filters: tuple[str, ...] = FILTERS
    sample_rate: float = 1000.0  # Hz (nominal; the filters take dt from the stamps)
    redesign_min_interval: float = 5.0  # s of sample time (parity_node's redesign_min_interval)


class Pipeline:
    def __init__(self, fusion: FusionOptions | None = None, options: PipelineOptions | None = None,
                 on_estimates: EstimateHook | None = None, on_residuals: ResidualHook | None = None) -> None:
        self.options = o = options or PipelineOptions()
        tunings = paper_tunings()
        self.bank = FilterBank(o.filters, 1.0 / o.sample_rate, {f: tunings[f] for f in o.filters})
        th, _ = load(default_thresholds_path())
        self.gen = ResidualGenerator(design(), th)
        self.core = FusionCore(fusion)
        self.on_estimates, self.on_residuals = on_estimates, on_residuals
        self.redesigns = 0
        self.samples = 0
        self.rejected = 0  # frames the EKF refused (missing channels)
        self._t0: int | None = None
        self._pnames: list[str] | None = None
        self._last_redesign = -np.inf

    def time_of(self, stamp_ns: int) -> float:
        """Sample time (s) of a stamp: seconds since the first sample fed."""
        return (stamp_ns - (self._t0 if self._t0 is not None else stamp_ns)) * 1e-9

    def feed(self, stamp_ns: int, names: Sequence[str], values: np.ndarray) -> None:
        """One measurement frame (names and values of /actuator/measurements)."""
        if self._t0 is None:
            self._t0 = stamp_ns
        t = self.time_of(stamp_ns)
        k = self.samples
        self.samples += 1
        o, core = self.options, self.core
        s = self.gen.process(stamp_ns, names, values)
        if s is not None:
            if self.on_residuals is not None:
                self.on_residuals(t, s)
            if k % o.parity_every == 0:
                if self._pnames is None:
                    self._pnames = frame_names(self.gen)
                core.update_parity(t, self._pnames, frame_values(s))
        try:
            self.bank.process(stamp_ns, names, values)
        except ValueError:
            self.rejected += 1
        if k % o.ekf_every != o.ekf_every - 1:
            return
        for name, f in self.bank.filters.items():
            if f.initialized:
                n, v = self.bank.estimates(name)
                core.update_ekf(name, t, n, v)
                if self.on_estimates is not None:
                    self.on_estimates(t, name, dict(zip(n, v)))
        self.bank.set_gating(*core.ekf_gating())
        if core.ekf_reset_requested:
            core.ekf_reset_requested = False
            self.bank.filters["ddv"].reset("sensor gated by the parity space")
        model = core.parity_model(t)
        if model is not None:
            p = self.gen.design.parameters.copy()
            for n, v in zip(*model):
                p[DDV.idx(n[4:])] = v
            if self.gen.set_resistances(p[COIL_RESISTANCES]) and t - self._last_redesign >= o.redesign_min_interval:
                self.gen.request_redesign(design(p))
                self.redesigns += 1
                self._last_redesign = t
