"""The fusion stage's parity models applied to a residual generator at their sample time (ROS-free).

One implementation for parity_node and the offline pipeline (``fdi_fusion.pipeline``) of the
adaptive coupling's parity side (paper section 5): a /fdi/parity_model frame (DDV parameter
values, ``ddv.<name>``) takes effect right before the first sample stamped at or after its stamp
(:mod:`actuator_sim.stamped_commands`): the coil voltages are corrected for the new coil
resistances from that sample on, and when the resistances moved more than the generator's
``redesign_threshold`` a re-design of every family starts, at most every
``redesign_min_interval`` s of sample time. A design takes some 0.5 s of CPU (seconds on a
loaded machine), so it is installed ``redesign_delay`` s of sample time after its start, not
when it happens to be ready: live (a worker thread) and offline (computed at once) install it at
the same sample. A design that is not ready by then is installed at the first sample after it
is, and counted late. The generator then warms the new design up beside the installed one and
switches over ``GeneratorOptions.redesign_warmup`` later (0.5 s at the defaults); no re-design
starts while one warms up.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from actuator_sim.parameters import DDV
from actuator_sim.stamped_commands import StampedQueue

from .design import Design, DesignOptions, design
from .generator import COIL_RESISTANCES, ResidualGenerator

MODEL_PREFIX = "ddv."  # channel names of a parity model frame: ddv.<DDV parameter name>


@dataclass
class ModelInputOptions:
    redesign_min_interval: float = 5.0  # s of sample time between the starts of two re-designs
    redesign_delay: float = 5.0  # s of sample time from a re-design's start to its installation
    background: bool = False  # compute designs in a worker thread (the node) or at once (offline)


def model_parameters(base: np.ndarray, names: Sequence[str], values: Sequence[float]) -> np.ndarray:
    """The DDV vector ``base`` with a model frame's values; raises ValueError (named) for an
    unknown parameter or a value outside its range (``DDV.validate``)."""
    if len(names) != len(values):
        raise ValueError(f"parity model: {len(names)} names but {len(values)} values")
    p = np.array(base, dtype=float)
    for name, value in zip(names, values):
        key = name[len(MODEL_PREFIX):] if name.startswith(MODEL_PREFIX) else name
        try:
            p[DDV.idx(key)] = float(value)
        except KeyError:
            raise ValueError(f"parity model: unknown DDV parameter {name!r}") from None
    DDV.validate(p)
    return p


def design_parameters(p: np.ndarray) -> np.ndarray:
    """The parameters a re-design is made for: the model's, with the four coil resistances at
    their mean. The equivalent-coil families (primary, secondary, nonlinear) are exact for equal
    coils only (the lane means obey the reduced model when the coils are equal, docs/parity.md),
    and the voltage correction ``-(R_j - R_design) i_j`` (exact for eq. 1) makes each lane look
    like the design's coil: with coil 3 alone 40 K warmer (healthy, 5 mm steps), the designs for
    the unequal coils left the f_u statistics at 2-2.7 limits for minutes; with the mean (which
    moved 4 %: no re-design) and the per-lane correction they stayed below 0.87."""
    q = np.array(p, dtype=float)
    q[COIL_RESISTANCES] = float(np.mean(q[COIL_RESISTANCES]))
    return q


class _Job:
    """One re-design: started at a sample, installed at ``install_ns``."""

    def __init__(self, p: np.ndarray, options: DesignOptions, install_ns: int, background: bool) -> None:
        self.install_ns = install_ns
        self.seconds = 0.0  # CPU-side duration of the design (wall clock)
        self.result: Design | None = None
        self.error: str | None = None
        self._thread: threading.Thread | None = None
        if background:
            self._thread = threading.Thread(target=self._run, args=(p, options), daemon=True)
            self._thread.start()
        else:
            self._run(p, options)

    def _run(self, p: np.ndarray, options: DesignOptions) -> None:
        t0 = time.perf_counter()
        try:
            self.result = design(p, options)
        except ValueError as e:
            self.error = str(e)
        self.seconds = time.perf_counter() - t0

    @property
    def ready(self) -> bool:
        return self._thread is None or not self._thread.is_alive()


class ModelInput:
    def __init__(self, gen: ResidualGenerator, design_options: DesignOptions | None = None,
                 options: ModelInputOptions | None = None,
                 log: Callable[[str], None] | None = None) -> None:
        self.gen = gen
        self.design_options = design_options or DesignOptions()
        self.options = options or ModelInputOptions()
        self.log = log or (lambda _msg: None)
        self.queue: StampedQueue[np.ndarray] = StampedQueue()
        self.models = 0  # models applied
        self.redesigns_started = 0
        self.late_designs = 0  # designs not ready at their installation sample
        self.failed_designs = 0
        self.last_error = ""
        self.last_design_seconds = 0.0  # how long the last installed design took to compute
        self.last_model: np.ndarray | None = None  # DDV parameters of the last model applied
        self._pending: np.ndarray | None = None  # the newest far model waiting for the rate limit
        self._job: _Job | None = None
        self._last_start_ns: int | None = None

    def receive(self, apply_ns: int, names: Sequence[str], values: Sequence[float]) -> bool:
        """Validate and queue one model frame (ValueError with the reason when refused); returns
        True when it is late (applied at the next sample)."""
        p = model_parameters(self.gen.design.parameters, names, values)
        return self.queue.push(apply_ns, p)

    def before_sample(self, stamp_ns: int) -> None:
        """Apply what is due at the sample ``stamp_ns`` (call before feeding that sample)."""
        for p in self.queue.due(stamp_ns):
            self.models += 1
            self.last_model = p
            if self.gen.set_resistances(p[COIL_RESISTANCES]):  # far: the linearization changes too
                self._pending = p
        job = self._job
        if job is not None and stamp_ns >= job.install_ns:
            if not job.ready:
                if job.install_ns >= 0:
                    self.late_designs += 1
                    self.log(f"re-design not ready at its installation sample ({self.options.redesign_delay} s "
                             "after its start): installed when ready, later than offline")
                    job.install_ns = -1  # counted once; installed at the first sample it is ready
                return
            self._job = None
            if job.result is not None:
                self.gen.request_redesign(job.result)  # installed by the generator at this sample
                self.last_design_seconds = job.seconds
            else:
                self.failed_designs += 1
                self.last_error = job.error or "design failed"
                self.log(f"re-design failed: {self.last_error}")
        if self._pending is not None and self._job is None and not self.gen.changing_over and (
                self._last_start_ns is None
                or stamp_ns - self._last_start_ns >= self.options.redesign_min_interval * 1e9):
            p, self._pending = self._pending, None
            self._last_start_ns = stamp_ns
            self.redesigns_started += 1
            self._job = _Job(design_parameters(p), self.design_options,
                             stamp_ns + round(self.options.redesign_delay * 1e9), self.options.background)

    @property
    def late(self) -> int:
        """Model frames that arrived after their sample, and designs installed late."""
        return self.queue.late + self.late_designs

    def wait(self) -> None:
        """Block until a design in the worker thread is done (end of an offline run, tests)."""
        if self._job is not None and self._job._thread is not None:
            self._job._thread.join()
