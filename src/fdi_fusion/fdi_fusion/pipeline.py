"""The EKF, parity and fusion cores chained per measurement sample, without ROS transport.

One definition of what the four-node graph does with a sample, for the offline harness
(simulated scenarios, :mod:`fdi_fusion.offline`), the bag analysis (``fdi_analyze``) and the
evaluation (``fdi_evaluate``), built from the nodes' own parameters
(:func:`fdi_fusion.settings.graph_settings`) and the same classes the nodes call:

- the gating and the parity model due at the sample are applied first
  (:class:`actuator_ekf.gating_input.GatingInput`, :class:`actuator_parity.model_input.ModelInput`,
  as ekf_node and parity_node do before they process the sample);
- the parity generator on the sample, its residual frame (the thin frame of /parity/residuals,
  :class:`actuator_parity.frames.ParityFrames`) to the coupling core
  (:class:`fdi_fusion.coupling.Coupling`, as fusion_node);
- the EKF filter bank on the sample, and its estimate frames on ekf_node's schedule
  (:class:`actuator_ekf.schedule.EstimateSchedule`) to the coupling core;
- the coupling outputs (gating, DDV restart, parity model), stamped with the sample they take
  effect at, back to the filter bank and the generator.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence

import numpy as np

from actuator_ekf import settings as ekf_settings
from actuator_ekf.gating_input import GatingInput
from actuator_ekf.schedule import EstimateSchedule
from actuator_parity import settings as parity_settings
from actuator_parity.design import Design
from actuator_parity.design_cache import nominal_design
from actuator_parity.frames import ParityFrames
from actuator_parity.generator import Sample
from actuator_parity.model_input import ModelInput
from actuator_sim.validated_intake import MeasurementIntake

from . import settings
from .coupling import Outputs, time_of_stamp
from .fusion import FusionCore, FusionOptions
from .input_check import InputCheck
from .settings import GraphSettings, graph_settings

EstimateHook = Callable[[float, str, dict[str, float]], None]  # (sample time s, filter, estimate frame)
ResidualHook = Callable[[float, Sample], None]

@functools.lru_cache(maxsize=1)
def default_settings() -> GraphSettings:
    """The graph's settings from the package configs alone (resolved once per process)."""
    return graph_settings()


@functools.lru_cache(maxsize=4)
def _design(sample_rate: float, primary_order: int, set_order: int) -> Design:
    return nominal_design(parity_settings.design_options(
        {"sample_rate": sample_rate, "design.primary_order": primary_order, "design.set_order": set_order}))


def _initial_design(v: dict) -> Design:
    """The first design for parity settings ``v``, made once per process and options (the
    generator copies what it changes): an evaluation suite builds hundreds of pipelines."""
    return _design(v["sample_rate"], v["design.primary_order"], v["design.set_order"])


class Pipeline:
    def __init__(self, fusion: FusionOptions | None = None, graph: GraphSettings | None = None,
                 on_estimates: EstimateHook | None = None, on_residuals: ResidualHook | None = None) -> None:
        """``graph``: the nodes' parameter values (default: their package configs); ``fusion``
        replaces the fusion options derived from them (tests and evaluation variants)."""
        self.settings = graph or default_settings()
        self._fusion = fusion
        self.intake = MeasurementIntake()  # the nodes' validated intake (actuator_sim.validated_intake)
        self.input_check = InputCheck()  # the coupling core's input contract, across restarts as fusion_node's
        self.on_estimates, self.on_residuals = on_estimates, on_residuals
        self.samples = 0  # frames fed (before the intake)
        self.rejected = 0  # frames the EKF or the generator refused (missing channels)
        self.restarts: list[tuple[int, int]] = []  # (newest stamp before, first stamp after) per source restart
        self._cores()

    def _cores(self) -> None:
        """The cores as a node graph starts them (also after a source restart: as new nodes)."""
        g = self.settings
        self.bank = ekf_settings.build(g.ekf)
        self.gating = GatingInput(self.bank)
        setup = parity_settings.build(g.parity, background=False, initial=_initial_design(g.parity))
        self.gen = setup.gen
        self.model_input = ModelInput(self.gen, setup.design_options, setup.model_options)
        self.core = FusionCore(self._fusion or settings.fusion_options(g.fusion))
        self.coupling = settings.coupling(self.core, g.fusion, clock=lambda: 0.0, time_of=self.time_of)
        self.schedule = EstimateSchedule(g.ekf["publish_rate"], g.ekf["sample_rate"])
        self._t0: int | None = None
        self._frames: ParityFrames | None = None

    @property
    def redesigns(self) -> int:
        return self.gen.counters.redesigns

    def time_of(self, stamp_ns: int) -> float:
        """Sample time (s) of a stamp: seconds since the first sample fed, with fusion_node's
        rounding (:func:`~fdi_fusion.coupling.time_of_stamp`): for a recording whose stamps start
        at 0 (sim_node, simulate) the core sees the very same times live and offline."""
        return time_of_stamp(stamp_ns - (self._t0 if self._t0 is not None else stamp_ns))

    def feed(self, stamp_ns: int, names: Sequence[str], values: np.ndarray) -> None:
        """One measurement frame (names and values of /actuator/measurements), through the
        nodes' validated intake: a refused frame is counted in ``intake.counters``; a source
        restart (the stamps start again, e.g. two runs in one recording) re-initialises every
        core, as it does each node, and the decisions are then those of the new run."""
        self.samples += 1
        restart, frames = self.intake.take(stamp_ns, names, np.asarray(values, dtype=np.float64))
        if restart:
            newest = self.bank.stamp_ns
            self.restarts.append((-1 if newest is None else newest, frames[0][0]))
            self._cores()
        for frame in frames:
            self._sample(*frame)

    def _sample(self, stamp_ns: int, names: Sequence[str], values: np.ndarray) -> None:
        if self._t0 is None:
            self._t0 = stamp_ns
        t = self.time_of(stamp_ns)
        self.model_input.before_sample(stamp_ns)
        try:
            s = self.gen.process(stamp_ns, names, values)
        except ValueError:  # a frame without the DDV channels: parity_node refuses it too
            self.rejected += 1
            s = None
        if s is not None:
            if self.on_residuals is not None:
                self.on_residuals(t, s)
            if self._frames is None:
                self._frames = ParityFrames(self.gen)
            f = self._frames
            residuals = f.residual_values(s)
            if self.input_check.residual(f.residual_names, residuals):  # as fusion_node (our own cores: none refused)
                self._apply(self.coupling.residual_frame(stamp_ns, f.residual_names, residuals))
        self.gating.before_sample(stamp_ns)
        try:
            used = self.bank.process(stamp_ns, names, values)
        except ValueError:
            self.rejected += 1
            return
        if used and self.schedule.due(stamp_ns):
            self._estimates(t)

    def finish(self) -> None:
        """Feed what the coupling core still holds (the EKF frames of the last samples)."""
        self._apply(self.coupling.finish())

    def _estimates(self, t: float) -> None:
        stamp_ns = self.bank.stamp_ns
        for name, f in self.bank.filters.items():
            if f.initialized:
                n, v = self.bank.estimates(name)
                if self.input_check.estimate(name, n, v):
                    self._apply(self.coupling.ekf_frame(name, stamp_ns, n, v))
                if self.on_estimates is not None:
                    self.on_estimates(t, name, dict(zip(n, v)))

    def _apply(self, outputs: list[Outputs]) -> None:
        """The coupling outputs to the filter bank and the generator (at their stamps)."""
        for o in outputs:
            if o.gating is not None:
                self.gating.receive(o.gating.apply_ns, o.gating.names, o.gating.values)
            if o.model is not None:
                self.model_input.receive(o.model.apply_ns, o.model.names, o.model.values)
