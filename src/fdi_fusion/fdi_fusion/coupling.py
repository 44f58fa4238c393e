"""The coupling core: one implementation of what fusion_node and the offline pipeline do with
the two methods' frames (paper section 5), with the clock injected.

- **Order.** The EKF (50 Hz) and the parity space (1 kHz) arrive on two topics with different
  delays (ekf_node takes its samples in 10 ms batches, parity_node in 3 ms ones). The fusion
  core sees them in one order fixed by the stamps alone: an EKF frame stamped ``e`` right before
  the first residual frame stamped after ``e + ekf_join`` (``ekf_join``: a fixed sample-time
  delay, longer than the EKF's usual lag behind the parity node). A residual frame that could be
  preceded by an EKF frame not yet received (its stamp is after the next expected EKF stamp
  plus ``ekf_join``) waits for it, at most ``reorder_wait`` s of the injected clock (wall time
  live: ekf_node may be gone, then the frames flow without waiting until it is back; offline the
  frames come in order and nothing waits). EKF frames that come after their place was passed are
  fed at once and counted (``late_ekf_frames``). The other way round, EKF frames wait for the
  residual stream to pass them, at most ``parity_wait`` s of the clock without any residual
  frame: parity_node may be gone, then the EKF frames flow without it (``parity_timeouts``) until
  a residual frame comes again, and the fusion core goes on with the EKF alone.
- **Outputs.** Right after the EKF frames of a sample the gating frame (when it changed) and the
  parity model (adaptive scheme, rate-limited) are computed and stamped with the sample time
  they take effect at: that sample plus ``delay`` s (:mod:`actuator_sim.stamped_commands`).
  ekf_node and parity_node (or the pipeline's filter bank and generator) apply them at that
  sample, so live and offline runs see the same coupling at the same samples.
- **Horizon.** :attr:`Coupling.horizon_ns`: the sample after which every output still to come
  takes effect. fusion_node sends it to ekf_node and parity_node, which hold the samples past it
  (:mod:`actuator_sim.coupling_horizon`), so that no output reaches them after its sample.
- **Decision changes.** :class:`DecisionChanges` says which decisions are new or re-classified
  since it last looked (fusion_node publishes and logs them, the offline tools put them in their
  timelines).
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from actuator_sim.channels import EKF_FILTERS
from actuator_sim.stamped_commands import Command

from .fusion import Decision, FusionCore

_FILTER_ORDER = {name: k for k, name in enumerate(EKF_FILTERS)}  # the order the pipeline feeds a sample's frames in
DEFAULT_DELAY = 0.2  # s of sample time from a coupling output's sample to the sample it takes effect at
DEFAULT_EKF_JOIN = 0.05  # s of sample time an EKF frame waits for the residual stream (see the module doc)
# EKF periods within which a filter's newest frame must be of the newest stamp for its next frame
# to be awaited: a filter that stopped publishing (restarted, not initialised) holds the residual
# frames back this long in sample time (60 ms at 50 Hz), while the frames of a burst may come up
# to this many stamps apart across the three estimate topics
ACTIVE_PERIODS = 3
# s the coupling delay must exceed ekf_join by for the coupling horizon to run ahead of the nodes:
# the fusion feeds an EKF stamp once a residual frame ekf_join after it came, and the nodes may
# run only a delay past it; 0.1 s is the next EKF frame and the three periods a stopped filter
# is waited for (ACTIVE_PERIODS), at ekf_node's 50 Hz. With less, fusion_node sends no horizon
HORIZON_MARGIN = 0.1


def time_of_stamp(stamp_ns: int) -> float:
    """Sample time (s) of a stamp, as the cores take it (the same rounding for every frame)."""
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    return sec + nsec * 1e-9


@dataclass(frozen=True)
class Outputs:
    """The coupling outputs of one sample (None: nothing to send)."""

    gating: Command | None = None
    model: Command | None = None


class Coupling:
    def __init__(self, core: FusionCore, delay: float = DEFAULT_DELAY, ekf_join: float = DEFAULT_EKF_JOIN,
                 parity_every: int = 1, reorder_wait: float = 0.5, parity_wait: float = 2.0,
                 clock: Callable[[], float] = time.monotonic,
                 time_of: Callable[[int], float] = time_of_stamp) -> None:
        """``delay``: s of sample time between computing an output and its taking effect (longer
        than the graph's lag behind the actuator, see fusion.yaml); ``ekf_join``: s of sample time
        after its stamp an EKF frame joins the residual stream; ``parity_every``: use every N-th
        residual frame; ``clock``: the clock of ``reorder_wait`` and ``parity_wait`` (s);
        ``time_of``: stamp (ns) to the core's sample time (s)."""
        for name, value in (("coupling delay", delay), ("ekf_join", ekf_join), ("reorder_wait", reorder_wait),
                            ("parity_wait", parity_wait)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0 s, got {value}")
        if parity_every < 1:
            raise ValueError(f"parity_every must be >= 1, got {parity_every}")
        self.core = core
        self.delay_ns = round(delay * 1e9)
        self.join_ns = round(ekf_join * 1e9)
        self.parity_every = parity_every
        self.reorder_wait = reorder_wait
        self.parity_wait = parity_wait
        self.clock = clock
        self.time_of = time_of
        self.residual_frames = 0  # residual frames fed (before parity_every)
        self.late_ekf_frames = 0  # EKF frames that came after their place in the order was passed
        self.timeouts = 0  # waits for an EKF frame given up after reorder_wait
        self.parity_timeouts = 0  # waits for the residual stream given up after parity_wait
        # clock of the last residual frame's arrival (before the first: of the first EKF frame's):
        # EKF frames queued parity_wait s after it flow without the residual stream
        self._residual_clock: float | None = None
        self._without_parity = False  # EKF frames are fed as they come until a residual frame does
        self._res: deque[tuple[int, Sequence[str], Sequence[float], float]] = deque()
        self._ekf: deque[tuple[int, str, Sequence[str], Sequence[float]]] = deque()
        self._last_ekf_ns: int | None = None
        self._period_ns: int | None = None  # smallest spacing of two EKF stamps seen
        self._expected_ns: int | None = None  # no EKF frame before this stamp is still to come
        # until the run's first EKF frame (or a reorder timeout), the first residual frame's stamp
        # stands in for the next expected EKF stamp: the residual frames wait for the first EKF
        # frames as for every later one. Symptom: they flowed until two EKF frames had given the
        # period, and an ekf_node that lagged more than ekf_join at a run's start had its first
        # frames fed late, out of the offline order (tests/fdi_fusion/test_coupling.py)
        self._first_ekf_due = True
        # the newest stamp received of each filter: a filter that published within the last
        # ACTIVE_PERIODS EKF periods of the newest stamp owes its next frame, and the residual
        # frames wait for it. Symptom: the DDV frame of a stamp moved the expectation on by a
        # period, the residual frames flowed past the stamp's place, and its two cylinder frames,
        # taken a moment later, were fed late: a fresh clone's fusion_graph_test at cb1d30f
        # isolated the leak at 4.13 s live, 4.11 s offline; offline with every EKF frame 80 ms
        # behind, 697 frames late and 4.13 s, then none and 4.11 s (benchmarks/lagging_ekf.py).
        # Looking one stamp back was not enough once ekf_node published a burst of stamps at once
        # (held for the coupling horizon, then let through): the DDV frames of several stamps
        # came before the cylinder frames of the first, and those were fed late
        # (tests/fdi_fusion/test_coupling.py, a fusion_node far behind at the start)
        self._newest_of: dict[str, int] = {}
        self.fed_ns: int | None = None  # stamp of the last residual frame fed to the core
        self.ekf_fed_ns: int | None = None  # the newest EKF stamp whose outputs were computed
        self.last_frame_late = False  # the last estimate frame was fed out of the stamp order
        self.newest_sent: dict[str, int | None] = {"gating": None, "model": None}  # outputs' stamps
        self._outputs: list[Outputs] = []

    def ekf_frame(self, filter_name: str, stamp_ns: int, names: Sequence[str],
                  values: Sequence[float]) -> list[Outputs]:
        """One estimate frame; returns the coupling outputs of what could be fed."""
        if self._residual_clock is None:
            self._residual_clock = self.clock()
        self._first_ekf_due = False
        last = self._last_ekf_ns
        if last is None or stamp_ns > last:
            if last is not None:
                gap = stamp_ns - last
                self._period_ns = gap if self._period_ns is None else min(self._period_ns, gap)
            self._last_ekf_ns = stamp_ns
        self._newest_of[filter_name] = max(stamp_ns, self._newest_of.get(filter_name, stamp_ns))
        late = not self._without_parity and self.fed_ns is not None and stamp_ns + self.join_ns < self.fed_ns
        self.last_frame_late = late or self._without_parity  # fed out of the stamp order
        # (not for a late frame: after a reorder timeout it would bring back the expectation the
        # timeout gave up)
        if self._period_ns is not None and not late:
            # the next stamp every filter that is still publishing owes
            recent = self._last_ekf_ns - ACTIVE_PERIODS * self._period_ns
            self._expected_ns = min(s for s in self._newest_of.values() if s >= recent) + self._period_ns
        if self._without_parity or late:  # parity_node gone, or its place in the order passed: fed now
            self.late_ekf_frames += late
            self._feed_ekf_frame(stamp_ns, filter_name, names, values)
            self._sample_outputs(stamp_ns)
        else:
            self._ekf.append((stamp_ns, filter_name, names, values))
            if len(self._ekf) > 1 and stamp_ns < self._ekf[-2][0]:  # reordered on the way: keep stamp order
                self._ekf = deque(sorted(self._ekf, key=lambda f: f[0]))
        return self._pump()

    def residual_frame(self, stamp_ns: int, names: Sequence[str], values: Sequence[float]) -> list[Outputs]:
        """One residual frame; returns the coupling outputs of what could be fed."""
        now = self.clock()
        self._residual_clock, self._without_parity = now, False
        if self._first_ekf_due and self._expected_ns is None:
            self._expected_ns = stamp_ns
        self._res.append((stamp_ns, names, values, now))
        return self._pump()

    def waiting(self) -> list[Outputs]:
        """Give up waiting for an EKF frame after ``reorder_wait`` s of the clock, or for the
        residual stream after ``parity_wait`` s (call periodically); returns the outputs of what
        could then be fed."""
        now = self.clock()
        if self._res and now - self._res[0][3] >= self.reorder_wait and self._blocked(self._res[0][0]):
            self.timeouts += 1
            self._expected_ns = None  # flow without waiting until the next EKF frame
            self._first_ekf_due = False
        out = self._pump()
        if (self._ekf and not self._res and self._residual_clock is not None
                and now - self._residual_clock >= self.parity_wait):
            # no residual frame for parity_wait s: parity_node is gone (killed, or never started).
            # Held, the EKF frames never reached the core (which then saw nothing at all) and
            # piled up here, 150 a second; fed, the EKF alone goes on deciding
            self.parity_timeouts += 1
            self._without_parity = True
            while self._ekf:
                self._feed_ekf_group()
            out += self._take()
        return out

    def finish(self) -> list[Outputs]:
        """Feed everything queued (end of an offline run)."""
        self._expected_ns = None
        self._first_ekf_due = False
        out = self._pump()
        while self._ekf:
            self._feed_ekf_group()
        return out + self._take()

    @property
    def horizon_works(self) -> bool:
        """The delay leaves the nodes room to run ahead of the fusion (:data:`HORIZON_MARGIN`)."""
        return self.delay_ns > self.join_ns + round(HORIZON_MARGIN * 1e9)

    @property
    def horizon_ns(self) -> int | None:
        """Every output not returned yet takes effect after this sample (None: nothing fed yet):
        the outputs to come are computed at EKF stamps after the newest fed and, unless late, not
        before the newest residual stamp fed less ``ekf_join`` (at it: in order, so 1 ns before);
        plus the delay. fusion_node sends it to the nodes, which hold their samples past it
        (``actuator_sim.coupling_horizon``). A late EKF frame's outputs may take effect before
        it: they are counted late. Symptom of the bound without the 1 ns: a live run's parity
        model stamped 1.279 s came 0.0 ms late (computed at the EKF frame of 1.079 s, in order
        with the residual frame of 1.129 s fed)."""
        bounds = [] if self.ekf_fed_ns is None else [self.ekf_fed_ns]
        if self.fed_ns is not None:
            bounds.append(self.fed_ns - self.join_ns - 1)
        return max(bounds) + self.delay_ns if bounds else None

    @property
    def waiting_frames(self) -> int:
        return len(self._res)

    def _blocked(self, stamp_ns: int) -> bool:
        return self._expected_ns is not None and stamp_ns > self._expected_ns + self.join_ns

    def _pump(self) -> list[Outputs]:
        while self._res and not self._blocked(self._res[0][0]):
            stamp_ns, names, values, _arrived = self._res.popleft()
            while self._ekf and self._ekf[0][0] + self.join_ns < stamp_ns:
                self._feed_ekf_group()
            self.fed_ns = stamp_ns
            self.residual_frames += 1
            if self.residual_frames % self.parity_every == 0:
                self.core.update_parity(self.time_of(stamp_ns), names, values)
        return self._take()

    def _take(self) -> list[Outputs]:
        out, self._outputs = self._outputs, []
        return out

    def _feed_ekf_group(self) -> None:
        """The queued EKF frames of the first stamp, in the filter bank's order whatever order
        they arrived in, then that sample's coupling outputs."""
        stamp_ns = self._ekf[0][0]
        group = []
        while self._ekf and self._ekf[0][0] == stamp_ns:
            group.append(self._ekf.popleft())
        for frame in sorted(group, key=lambda f: _FILTER_ORDER.get(f[1], len(_FILTER_ORDER))):
            self._feed_ekf_frame(*frame)
        self._sample_outputs(stamp_ns)

    def _feed_ekf_frame(self, stamp_ns: int, name: str, names: Sequence[str], values: Sequence[float]) -> None:
        self.core.update_ekf(name, self.time_of(stamp_ns), names, values)

    def _sample_outputs(self, stamp_ns: int) -> None:
        apply_ns = stamp_ns + self.delay_ns
        self.ekf_fed_ns = stamp_ns if self.ekf_fed_ns is None else max(self.ekf_fed_ns, stamp_ns)
        gating = self.core.gating_update(self.time_of(apply_ns))
        model = self.core.parity_model(self.time_of(stamp_ns))
        for topic, out in (("gating", gating), ("model", model)):
            if out is not None:
                self.newest_sent[topic] = max(apply_ns, self.newest_sent[topic] or apply_ns)
        if gating is not None or model is not None:
            self._outputs.append(Outputs(None if gating is None else Command.of(apply_ns, *gating),
                                         None if model is None else Command.of(apply_ns, *model)))


class DecisionChanges:
    """Which decisions are new or changed class since the last :meth:`poll`."""

    def __init__(self) -> None:
        self._seen: dict[str, str] = {}

    def poll(self, decisions: dict[str, Decision]) -> list[tuple[str, Decision]]:
        changed = [(c, d) for c, d in sorted(decisions.items()) if self._seen.get(c) != d.fault_class]
        for c, d in changed:
            self._seen[c] = d.fault_class
        return changed

    def cleared(self, decisions: dict[str, Decision]) -> bool:
        """Decisions were removed (a reset) since the last poll; forgets them."""
        gone = [c for c in self._seen if c not in decisions]
        for c in gone:
            del self._seen[c]
        return bool(gone)
