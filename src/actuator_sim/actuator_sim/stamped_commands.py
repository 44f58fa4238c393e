"""Commands that take effect at a sample time, not when they arrive (the coupling's clock).

The fusion stage sends the EKF its gating and the parity node its model (paper section 5). If a
node applied them when they arrive, the sample they take effect at would depend on how far each
process lags behind the actuator, and a live run would differ from the offline analysis of its
recording. Instead every command carries the sample time it takes effect at (its stamp: the
sample it was computed at plus the fusion's fixed ``coupling_delay``), and the receiver applies
it right before the first sample stamped at or after it. The offline pipeline uses the same
class, so both apply a command at the same sample. A command that arrives after that sample was
processed is applied before the next one and counted as late (then live and offline differ,
and the node says so); a command stamped 0 (a frame published by hand) applies at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

T = TypeVar("T")


@dataclass(frozen=True)
class Command:
    """One coupling output: named values that take effect at sample time ``apply_ns``."""

    apply_ns: int
    names: tuple[str, ...]
    values: tuple[float, ...]

    @staticmethod
    def of(apply_ns: int, names: Sequence[str], values: Sequence[float]) -> Command:
        if len(names) != len(values):
            raise ValueError(f"a command needs one value per name, got {len(names)} names and {len(values)} values")
        return Command(int(apply_ns), tuple(names), tuple(float(v) for v in values))


class StampedQueue(Generic[T]):
    """Items released at the first sample stamped at or after their ``apply_ns``, in stamp order
    (equal stamps: arrival order)."""

    def __init__(self) -> None:
        self._items: list[tuple[int, int, T]] = []
        self._arrivals = 0
        self.last_stamp_ns: int | None = None  # newest sample the receiver processed
        self.late = 0  # items that arrived after their sample had been processed
        self.last_late_ns = 0  # by how much the last late one missed its sample (ns)

    def push(self, apply_ns: int, item: T) -> bool:
        """Queue ``item``; returns True when it is late (its sample was already processed)."""
        late = apply_ns > 0 and self.last_stamp_ns is not None and apply_ns <= self.last_stamp_ns
        if late:
            self.late += 1
            self.last_late_ns = self.last_stamp_ns - apply_ns
        self._items.append((apply_ns, self._arrivals, item))
        self._arrivals += 1
        self._items.sort(key=lambda e: (e[0], e[1]))
        return late

    def late_message(self, what: str, apply_ns: int) -> str:
        """The log line of a late item (the integration tests look for its wording)."""
        return (f"{what} stamped {apply_ns * 1e-9:.3f} s arrived after that sample "
                f"({self.last_late_ns * 1e-6:.1f} ms late): applied at the next sample")

    def due(self, stamp_ns: int) -> list[T]:
        """The items to apply before the sample stamped ``stamp_ns`` (call once per sample)."""
        if self.last_stamp_ns is None or stamp_ns > self.last_stamp_ns:
            self.last_stamp_ns = stamp_ns
        if not self._items or self._items[0][0] > stamp_ns:
            return []
        n = 0
        while n < len(self._items) and self._items[n][0] <= stamp_ns:
            n += 1
        out = [e[2] for e in self._items[:n]]
        del self._items[:n]
        return out

    def __len__(self) -> int:
        return len(self._items)

    def clear(self) -> None:
        self._items.clear()
