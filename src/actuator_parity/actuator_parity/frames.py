"""The two frames parity_node publishes: one definition for the node and the offline pipeline.

- The **residual frame** (``/parity/residuals``, every sample) carries what the decision stage
  reads and nothing else: per residual ``<family>.<residual>.alarm_mean`` and ``.alarm_var``
  (0/1), the secondary fault levels ``secondary.<fault>.level``, the LVDT lane offsets
  ``spool_offset.<j>`` and lane fits ``spool_fit.<q>.<j>`` — 55 channels with the four families
  instead of 100, about a third of the bytes (the channel names dominate a frame).
- The **statistics frame** (``/parity/statistics``, every ``statistics_every``-th sample) is the
  whole sample in :func:`~actuator_parity.generator.frame_names` order: the raw residual in noise
  units and its recursive ``.mean`` and ``.var`` as well, for plots and for users who tune
  thresholds.

The residual frame's channels keep their names from the whole frame, so a consumer that reads
``.alarm_mean`` or ``spool_fit.slope.1`` by name reads either frame the same way.
"""

from __future__ import annotations

import numpy as np

from .generator import ResidualGenerator, Sample, frame_names, frame_values


class ParityFrames:
    """Channel names and values of both frames for one generator's layout."""

    def __init__(self, gen: ResidualGenerator) -> None:
        self.statistics_names: tuple[str, ...] = tuple(frame_names(gen))
        # the raw residual and its statistics are left out; every other channel stays, in order
        statistics_only = {c for r in gen.names for c in (r, f"{r}.mean", f"{r}.var")}
        keep = [k for k, n in enumerate(self.statistics_names) if n not in statistics_only]
        self.residual_names: tuple[str, ...] = tuple(self.statistics_names[k] for k in keep)
        self._keep = np.asarray(keep, dtype=np.intp)

    def residual_values(self, s: Sample) -> np.ndarray:
        """The residual frame of one sample (a new array, in :attr:`residual_names` order)."""
        return frame_values(s)[self._keep]

    @staticmethod
    def statistics_values(s: Sample) -> np.ndarray:
        """The statistics frame of one sample (the sample's own array: do not modify it)."""
        return frame_values(s)
