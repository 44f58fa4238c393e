"""fusion_node's two input streams across a source restart (a new sim_node, a second replay).

ekf_node and parity_node see a restart in the measurements (:mod:`actuator_sim.validated_intake`)
and start again as new nodes; fusion_node sees it in the residual stream, whose stamps jump back
the same way: the measurements' own intake (:class:`~actuator_sim.validated_intake.
MeasurementIntake`, without channel ranges: the values are :mod:`fdi_fusion.input_check`'s)
holds the first frame of the new time base until the next one confirms it, and the node then starts a new coupling core
and feeds it the held frame first. The EKF frames of the new run may come before that residual
frame (the two nodes publish independently): an estimate frame stamped far before the residual
stream's newest one is kept here as well as fed as today (a late frame: the restarted ekf_node
of a running source replays its history that way; the coupling outputs of such a frame are not
sent when the coupling takes it late, its place in the stamp order passed: stamped 0.1 s or more
before the residual stream, they belong to another run or re-write the gating of samples long
passed. A frame that far behind the newest residual frame but in its place is sent: parity_node
runs up to the coupling delay ahead of the EKF stamps the fusion has fed,
actuator_sim.coupling_horizon), and at a restart the kept ones that came after
the last in-order estimate frame go to the new core first, in their order — so the new core sees
the same frames a freshly started fusion_node would.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

from actuator_sim.validated_intake import MAX_AHEAD, RESTART_BACK, Frame, MeasurementIntake

EkfFrame = tuple[str, int, Sequence[str], Sequence[float]]
EARLY_EKF_FRAMES = 250  # 5 s of one filter's 50 Hz frames: more than a new run sends before its residuals


class SourceRestarts:
    """``residual(frame) -> (restart, frames)`` and ``ekf(frame, newest_residual_ns)``."""

    def __init__(self, restart_back: float = RESTART_BACK, max_ahead: float = MAX_AHEAD) -> None:
        # the residual stream's stamps, by the measurements' own rules and code (its values are
        # fdi_fusion.input_check's: no channel ranges here)
        self.stamps = MeasurementIntake(ranges={}, restart_back=restart_back, max_ahead=max_ahead)
        self.back_ns = self.stamps.stamps.back_ns
        self._early: deque[EkfFrame] = deque(maxlen=EARLY_EKF_FRAMES)

    def residual(self, stamp_ns: int, names: Sequence[str], values: np.ndarray) -> tuple[bool, tuple[Frame, ...]]:
        """The residual frames to feed now (0, 1 or 2), and whether a new core must take them."""
        return self.stamps.take(stamp_ns, names, values)

    @property
    def restarts(self) -> int:
        return self.stamps.counters.restarts

    @property
    def refused(self) -> int:
        """Residual frames reordered or repeated, or held and not followed."""
        return self.stamps.counters.refused

    def ekf(self, frame: EkfFrame, late: bool = True) -> bool:
        """Note an estimate frame (fed to the current core as well, ``late``: out of the stamp
        order): kept while it is far before the residual stream's newest stamp and late (returns
        True), forgotten once an in-order one comes."""
        newest = self.newest_ns
        if late and newest is not None and frame[1] < newest - self.back_ns:
            self._early.append(frame)
            return True
        self._early.clear()
        return False

    def early_ekf(self) -> list[EkfFrame]:
        """The kept estimate frames (for the new core after a restart), in their order; forgets them."""
        frames = list(self._early)
        self._early.clear()
        return frames

    @property
    def newest_ns(self) -> int | None:
        return self.stamps.stamps.newest
