"""How far ekf_node and parity_node may run ahead of the fusion stage (ROS-free).

Symptom: in 0-2 of the fusion graph test's 13 cases a run, a coupling command of the run's first
second (a gating frame, a parity model) reached its node 50-290 ms after the sample it was
stamped for; the node applied it at the next sample and the live run differed from the offline
one there (docs/fusion.md, "One coupling core"). Cause: a command takes effect ``coupling_delay``
(0.2 s) after the sample the fusion computed it at, and at a run's start, or on a busy machine,
fusion_node can fall further behind the two nodes than that. Nothing told the nodes how far the
fusion had got.

So fusion_node says it, on ``/fdi/coupling_horizon`` (:class:`HorizonFrame`, the latest frame
latched), after the commands of a batch it has fed, once it moved :data:`HORIZON_STEP` or more:

- the **horizon**, the frame's stamp: every command still to come takes effect after it (the
  fusion's newest EKF stamp fed, or its newest residual stamp fed less ``ekf_join``, whichever is
  later, plus the delay: ``fdi_fusion.coupling.Coupling.horizon_ns``);
- the apply stamps of the newest gating frame and parity model sent: the horizon is used only
  once the command it covers has come (the two topics are independent, a horizon may overtake
  a command), and the commands keep their own 5 s of history, which horizons would crowd out;
- the coupling delay: before a run's first horizon the node holds the samples past its first
  sample plus the delay, since the fusion's first commands take effect no sooner.

A node that has had no horizon frame in this run is held only by that first-sample rule, once it
knows the delay; one that never had one (fusion_node not running, or a scheme without coupling)
is not held. A sample that comes after a gap in the stream (over :data:`GAP`) is not held: the
fusion can move the horizon past the gap only with the samples after it (the offline pipeline
applies the commands the fusion computes there late too), so the node goes on unheld until a
horizon ahead of its samples comes (``gap_passes``). A sample waits at most ``wait`` s (wall
time, the nodes' ``horizon_wait``) from its arrival: fusion_node may be gone or too slow. Then
the node goes on without holding (``released``, counted and logged) until a horizon ahead of its
samples comes again. The offline pipeline needs none of this: it feeds the coupling in stamp
order, so its commands are always in time.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

from .param_spec import Param
from .validated_intake import MAX_AHEAD

# the channels of a horizon frame (s; the stamps as seconds before the horizon, -1: none yet)
DELAY_CHANNEL = "coupling.delay"
COVERS_CHANNELS = {"gating": "coupling.gating_before", "model": "coupling.model_before"}
HORIZON_CHANNELS = (DELAY_CHANNEL, *COVERS_CHANNELS.values())
# s (wall): a node that had a horizon frame this recently keeps the delay across a source restart
# (fusion_node repeats its newest frame every second: it is alive); one gone longer holds nothing
ALIVE = 2.5
# s: a sample this much after the node's last one comes after a gap (the EKF filters restart
# after a gap over 50 ms too, actuator_ekf's max_gap): it is not held (module doc)
GAP = 0.05
GAP_NS = round(GAP * 1e9)
# a horizon further than the measurements' own bound for a stamp far ahead (validated_intake's
# MAX_AHEAD, 1 s) past a node's newest sample plus the delay is another run's
MAX_AHEAD_NS = round(MAX_AHEAD * 1e9)

# 0.8 s: the longest start-up lag the fusion graph test logged was 0.2 s of delay + 0.39 s late, so
# a shorter wait would give up on a living fusion_node; and under fusion_node's stale_after (1 s):
# a lagging fusion_node that holds a node back does not call it stale for that
HORIZON_WAIT = 0.8
HORIZON_WAIT_PARAM = Param(
    "horizon_wait", HORIZON_WAIT, "Seconds (wall time) a sample may wait for fusion_node's coupling horizon "
    "(its commands for that sample all sent) before the node goes on without it (0 = never wait)",
    0.0, 10.0, read_only=True)

# s of sample time the horizon must have moved before fusion_node sends it again: it moves with
# every residual frame fed (1 kHz), and a frame per fusion batch cost 0.05-0.06 core in each of
# fusion_node and parity_node (graph_benchmark, 2026-12-25); the nodes may run the delay less
# ekf_join (0.15 s) ahead of the fusion, so 10 ms of granularity holds nothing back
HORIZON_STEP = 0.01
HORIZON_STEP_NS = round(HORIZON_STEP * 1e9)

F = TypeVar("F")  # a sample frame: (stamp_ns, names, values)


def horizon_due(horizon_ns: int | None, sent_ns: int | None) -> bool:
    """fusion_node sends ``horizon_ns`` now (``sent_ns``: the last it sent, None: none this run)."""
    if horizon_ns is None:
        return False
    return sent_ns is None or horizon_ns < sent_ns or horizon_ns - sent_ns >= HORIZON_STEP_NS


@dataclass(frozen=True)
class HorizonFrame:
    """One /fdi/coupling_horizon frame (module doc); stamps in ns, None: none yet."""

    horizon_ns: int  # 0: nothing fed yet (the delay alone)
    delay: float  # s
    covers: dict[str, int | None]  # per command topic ("gating", "model"): the newest command sent

    def encode(self) -> tuple[tuple[str, ...], tuple[float, ...]]:
        def before(ns: int | None) -> float:
            return -1.0 if ns is None else (self.horizon_ns - ns) * 1e-9

        return HORIZON_CHANNELS, (self.delay, *(before(self.covers[k]) for k in COVERS_CHANNELS))

    @staticmethod
    def decode(stamp_ns: int, names: Sequence[str], values: Sequence[float]) -> HorizonFrame:
        """Raises ValueError naming what is wrong (a missing channel, a value not finite or < 0)."""
        got = dict(zip(names, values))
        if len(names) != len(values) or any(c not in got for c in HORIZON_CHANNELS):
            raise ValueError(f"horizon frame needs the channels {', '.join(HORIZON_CHANNELS)} with a value each, "
                             f"got {list(names)}")
        delay = float(got[DELAY_CHANNEL])
        if not (math.isfinite(delay) and delay >= 0.0):
            raise ValueError(f"horizon frame with coupling delay {delay}: needs a finite value >= 0 s")

        def stamp(channel: str) -> int | None:
            v = float(got[channel])
            if v == -1.0:
                return None
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"horizon frame with {channel} = {v}: needs a finite value >= 0 s (or -1: none)")
            return stamp_ns - round(v * 1e9)

        return HorizonFrame(int(stamp_ns), delay, {k: stamp(c) for k, c in COVERS_CHANNELS.items()})


class CouplingHorizon(Generic[F]):
    """A node's samples, held while they are past the fusion stage's horizon (module doc).

    ``topic``: the node's command topic (``gating`` or ``model``). ``push`` each sample frame
    (``frame[0]``: its stamp in ns) as it is taken, tell ``command`` the stamp of each command,
    ``receive`` each horizon frame, and process what ``take`` returns, in order (call it after
    every batch too: a horizon releases samples, and a wait runs out, between two samples)."""

    def __init__(self, topic: str, wait: float = HORIZON_WAIT, clock: Callable[[], float] = time.monotonic) -> None:
        if topic not in COVERS_CHANNELS:
            raise ValueError(f"unknown command topic {topic!r}: one of {', '.join(COVERS_CHANNELS)}")
        if not (math.isfinite(wait) and wait >= 0.0):
            raise ValueError(f"horizon_wait must be finite and >= 0 s, got {wait}")
        self.topic = topic
        self.wait = wait
        self.clock = clock
        self.released = False  # gave up waiting: not held until a horizon ahead of the samples comes
        self.holds = 0  # waits: a sample past the horizon came to the head of the queue
        self.releases = 0  # waits given up after ``wait`` s
        self.gap_passes = 0  # samples after a gap let through unheld
        self.ignored = 0  # horizon frames of another run (far ahead of the samples)
        self.longest_hold = 0.0  # s (wall) of the longest wait that ended with the horizon
        self._pending: deque[tuple[F, float]] = deque()  # with their arrival (clock)
        self._releases_told = 0
        self._heard: float | None = None  # clock of the last horizon frame
        self._start_run()

    def _start_run(self) -> None:
        self.delay_ns: int | None = None  # the fusion's coupling delay, from its horizon frames
        self.horizon_ns: int | None = None  # the newest horizon in use (its command has come)
        self.first_ns: int | None = None  # this run's first sample
        self.last_ns: int | None = None  # the newest sample let through
        self.newest_ns: int | None = None  # the newest sample pushed
        self.newest_command_ns: int | None = None  # the newest command stamp received
        self._waiting: HorizonFrame | None = None  # a horizon whose command has not come yet
        self._held_since: float | None = None

    # -- inputs --------------------------------------------------------------------------
    def receive(self, frame: HorizonFrame) -> bool:
        """One horizon frame; returns True when it ends a release (the node is held again)."""
        self._heard = self.clock()
        if self.delay_ns is None and self.last_ns is not None and self.first_ns is not None:
            # the delay first comes with the node already past its run's first commands (fusion_node
            # started after it): not held until a horizon ahead of its samples comes
            self.released = self.last_ns > self.first_ns + round(frame.delay * 1e9)
        self.delay_ns = round(frame.delay * 1e9)
        if frame.horizon_ns <= 0:
            return False
        if self.newest_ns is not None and frame.horizon_ns > self.newest_ns + self.delay_ns + MAX_AHEAD_NS:
            self.ignored += 1
            return False
        self._waiting = frame
        return self._use_waiting()

    def command(self, apply_ns: int) -> bool:
        """A command of the node's topic arrived (stamped ``apply_ns``); True: a release ended."""
        if self.newest_command_ns is None or apply_ns > self.newest_command_ns:
            self.newest_command_ns = apply_ns
        return self._use_waiting()

    def push(self, frame: F) -> None:
        if self.first_ns is None:
            self.first_ns = frame[0]
        self.newest_ns = frame[0]
        self._pending.append((frame, self.clock()))

    def _use_waiting(self) -> bool:
        f = self._waiting
        if f is None:
            return False
        covered = f.covers[self.topic]
        if covered is not None and (self.newest_command_ns is None or self.newest_command_ns < covered):
            return False  # its command is still on the way
        self._waiting = None
        self.horizon_ns = f.horizon_ns
        if self.released and (self.last_ns is None or self.horizon_ns > self.last_ns):
            self.released = False
            return True
        return False

    # -- the hold --------------------------------------------------------------------------
    @property
    def limit_ns(self) -> int | None:
        """The newest stamp a sample may have to be processed now (None: not held)."""
        if self.wait == 0.0 or self.released or self.delay_ns is None or self.first_ns is None:
            return None
        floor = self.first_ns + self.delay_ns  # the run's first commands take effect no sooner
        return floor if self.horizon_ns is None else max(floor, self.horizon_ns)

    def take(self) -> list[F]:
        """The pending samples that may be processed now, in order."""
        out: list[F] = []
        while self._pending:
            frame, arrived = self._pending[0]
            stamp = frame[0]
            limit = self.limit_ns
            if limit is not None and stamp > limit and self.last_ns is not None and stamp - self.last_ns > GAP_NS:
                self.released = True  # after a gap: unheld until a horizon ahead of the samples
                self.gap_passes += 1
            elif limit is not None and stamp > limit:
                now = self.clock()
                if self._held_since is None:
                    self._held_since = now
                    self.holds += 1
                if now - arrived < self.wait:
                    break
                self.released = True
                self.releases += 1
            elif self._held_since is not None:
                self.longest_hold = max(self.longest_hold, self.clock() - self._held_since)
            self._held_since = None
            self._pending.popleft()
            out.append(frame)
            self.last_ns = stamp
        return out

    def restart(self) -> list[F]:
        """A new run of the source: returns the old run's pending samples (process them first,
        unheld); the next pushed sample is the new run's first. The delay stays known while
        fusion_node is alive (a horizon frame within :data:`ALIVE` s): the new run is held past
        its first sample + the delay until the fusion's horizons of it come; a fusion_node gone
        since holds nothing."""
        old = [f for f, _ in self._pending]
        self._pending.clear()
        alive = self._heard is not None and self.clock() - self._heard <= ALIVE
        delay = self.delay_ns if alive else None
        self._start_run()
        self.delay_ns = delay
        self.released = False
        return old

    # -- reports ---------------------------------------------------------------------------
    def new_release(self) -> str | None:
        """The log line of a release since the last call (None: none)."""
        if self.releases == self._releases_told:
            return None
        self._releases_told = self.releases
        last = "none yet this run" if self.horizon_ns is None else f"the last at {self.horizon_ns * 1e-9:.3f} s"
        return (f"no coupling horizon from fusion_node past the samples for {self.wait:g} s ({last}): samples go on "
                "without waiting for it until a horizon ahead of them comes")

    def engaged_message(self) -> str:
        """The log line of a horizon that ends a release."""
        return (f"coupling horizon {self.horizon_ns * 1e-9:.3f} s from fusion_node ahead of the samples again: "
                "samples past it wait for it")

    def summary(self) -> str:
        """For the node's stop line."""
        return (f"{self.holds} wait(s) for the coupling horizon (longest {self.longest_hold * 1e3:.0f} ms), "
                f"{self.releases} given up, {self.gap_passes} gap(s) passed unheld, "
                f"{self.pending} sample(s) held at the stop")

    @property
    def pending(self) -> int:
        return len(self._pending)

    def as_dict(self) -> dict[str, int | str]:
        """The counters for /diagnostics."""
        return {"held_samples": self.pending, "horizon_holds": self.holds, "horizon_releases": self.releases,
                "horizon_gap_passes": self.gap_passes,
                "longest_horizon_hold_ms": f"{self.longest_hold * 1e3:.1f}", "horizons_ignored": self.ignored,
                "coupling_horizon": "none" if self.limit_ns is None else f"{self.limit_ns * 1e-9:.3f}"}
