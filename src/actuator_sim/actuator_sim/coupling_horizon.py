"""How far ekf_node and parity_node may run ahead of the fusion stage (ROS-free).

Symptom: in 0-2 of the fusion graph test's 13 cases a run, a coupling command of the run's first
second (a gating frame, a parity model) reached its node 50-290 ms after the sample it was
stamped for; the node applied it at the next sample and the live run differed from the offline
one there (docs/fusion.md, "One coupling core"). Cause: a command takes effect ``coupling_delay``
(0.2 s) after the sample the fusion computed it at, and at a run's start, or on a busy machine,
fusion_node can fall further behind the two nodes than that. Nothing told the nodes how far the
fusion had got.

So fusion_node says it: after the commands of each EKF frame it has fed, it sends a **horizon
frame** on each coupling topic, stamped with the newest sample its commands are complete for
(that EKF stamp plus the delay: every command still to come takes effect after it), with the
delay as its one value (:data:`HORIZON_CHANNEL`). One topic carries the commands and the horizon
in the order they were sent, so a horizon never overtakes a command it covers. A node holds every
sample stamped after the horizon until a newer horizon comes; at a run's start (before the run's
first horizon) it holds the samples past its first sample plus the delay, since the fusion's
first commands take effect no sooner. A node that has never had a horizon frame (fusion_node not
running, or a scheme without coupling) is not held.

A hold is bounded in wall time (``wait``, the nodes' ``horizon_wait``): fusion_node may be gone.
Past it the node goes on without holding (``released``, counted and logged) until a horizon
ahead of its samples comes again. The offline pipeline needs none of this: it feeds the
coupling in stamp order, so its commands are always in time.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable, Sequence
from typing import Generic, TypeVar

from .param_spec import Param

HORIZON_CHANNEL = "coupling.delay"  # the one channel of a horizon frame: the coupling delay (s)

# 0.8 s: the longest start-up lag the fusion graph test logged was 0.2 s of delay + 0.39 s late, so
# a shorter wait would give up on a living fusion_node; and under fusion_node's stale_after (1 s),
# so that a node held for a gone fusion_node still reaches the others before they call it stale
HORIZON_WAIT = 0.8
HORIZON_WAIT_PARAM = Param(
    "horizon_wait", HORIZON_WAIT, "Seconds (wall time) a sample may wait for fusion_node's coupling horizon "
    "(its commands for that sample all sent) before the node goes on without it (0 = never wait)",
    0.0, 10.0, read_only=True)

F = TypeVar("F")  # a sample frame: (stamp_ns, names, values)


def horizon_delay(names: Sequence[str], values: Sequence[float]) -> float | None:
    """The coupling delay (s) of a horizon frame; None for a command frame."""
    if len(names) != 1 or names[0] != HORIZON_CHANNEL:
        return None
    delay = float(values[0]) if len(values) == 1 else math.nan
    if not (math.isfinite(delay) and delay >= 0.0):
        raise ValueError(f"horizon frame with coupling delay {values!r}: needs one finite value >= 0 s")
    return delay


class CouplingHorizon(Generic[F]):
    """A node's samples, held while they are past the fusion stage's horizon (module doc).

    ``push`` each sample frame (``frame[0]``: its stamp in ns) as it is taken, ``receive`` each
    horizon frame, and process what ``take`` returns, in order (call it after every batch too: a
    horizon frame releases samples, and the wait runs out, between two samples)."""

    def __init__(self, wait: float = HORIZON_WAIT, clock: Callable[[], float] = time.monotonic) -> None:
        if not (math.isfinite(wait) and wait >= 0.0):
            raise ValueError(f"horizon_wait must be finite and >= 0 s, got {wait}")
        self.wait = wait
        self.clock = clock
        self.delay_ns: int | None = None  # the fusion's coupling delay, from its horizon frames
        self.horizon_ns: int | None = None  # the newest horizon of this run
        self.first_ns: int | None = None  # this run's first sample
        self.last_ns: int | None = None  # the newest sample let through
        self.released = False  # gave up waiting: not held until a horizon ahead of the samples comes
        self.holds = 0  # waits: a sample past the horizon came to the head of the queue
        self.releases = 0  # waits given up after ``wait`` s
        self.longest_hold = 0.0  # s (wall) of the longest wait that ended with the horizon
        self._pending: deque[F] = deque()
        self._held_since: float | None = None

    def receive(self, horizon_ns: int, delay: float) -> bool:
        """One horizon frame (stamp 0: the delay alone, no sample fed yet); returns True when it
        ends a release (the node is held again)."""
        self.delay_ns = round(delay * 1e9)
        if horizon_ns > 0:
            self.horizon_ns = horizon_ns
        if self.released and self.horizon_ns is not None and (self.last_ns is None or self.horizon_ns > self.last_ns):
            self.released = False
            return True
        return False

    def push(self, frame: F) -> None:
        if self.first_ns is None:
            self.first_ns = frame[0]
        self._pending.append(frame)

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
            limit = self.limit_ns
            stamp = self._pending[0][0]
            if limit is not None and stamp > limit:
                now = self.clock()
                if self._held_since is None:
                    self._held_since = now
                    self.holds += 1
                if now - self._held_since < self.wait:
                    break
                self.released = True
                self.releases += 1
            elif self._held_since is not None:
                self.longest_hold = max(self.longest_hold, self.clock() - self._held_since)
            self._held_since = None
            out.append(self._pending.popleft())
            self.last_ns = stamp
        return out

    def restart(self) -> list[F]:
        """A new run of the source: returns the old run's pending samples (process them first,
        unheld); the next pushed sample is the new run's first. The delay stays known."""
        old = list(self._pending)
        self._pending.clear()
        self.horizon_ns = self.first_ns = self.last_ns = self._held_since = None
        self.released = False
        return old

    def release_message(self) -> str:
        """The log line of the last release (the nodes log it once per release)."""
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
                f"{self.releases} given up")

    @property
    def pending(self) -> int:
        return len(self._pending)

    def as_dict(self) -> dict[str, int | str]:
        """The counters for /diagnostics."""
        return {"held_samples": self.pending, "horizon_holds": self.holds, "horizon_releases": self.releases,
                "longest_horizon_hold_ms": f"{self.longest_hold * 1e3:.1f}",
                "coupling_horizon": "none" if self.limit_ns is None else f"{self.limit_ns * 1e-9:.3f}"}
