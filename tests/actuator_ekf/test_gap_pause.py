"""A filter fed a thinned stream keeps its parameter estimates (Tuning.gap_hold).

A restarted ekf_node, a late joiner starved under load, read every second or third measurement
for seconds (the fusion graph test's healthy case, docs/fusion.md). Across each short gap the
filter predicts with the inputs held, which are not the plant's, and with the parameter updates
running the model error went into the parameters: D_vis at hundreds of N*s/m, F_C at 25 N,
false valve decisions. The parameter updates now pause from each sample over a gap for
``gap_hold``; the states follow the measurements through the pause.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers import same_filter

from actuator_ekf.filters import FilterBank
from actuator_ekf.tuning import cylinder_tuning, ddv_tuning
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.parameters import DDV
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

NAMES = list(MEASUREMENT_CHANNELS)
D_VIS, F_C = DDV.default()[DDV.idx("viscous_damping")], DDV.default()[DDV.idx("coulomb_friction")]
PILOT = {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.6}  # the graph test's
STEPS = {"type": "step", "amplitude": 0.005, "period": 0.25}
THINNED = (6.0, 8.0)  # s: the span of the stream thinned


def _thinned_run(seconds: float, keep_one_in: int, gap_hold: float | None, filters=("ddv",),
                 implementation: str = "compiled", thinned: tuple[float, float] = THINNED,
                 tunings: dict | None = None, profile: dict = PILOT) -> tuple[dict[str, np.ndarray], FilterBank]:
    """A healthy run (the pilot profile) through the filters, every ``keep_one_in``-th sample only
    (at random) in the span ``thinned``; the DDV filter's D_vis and F_C after every sample."""
    sim = Simulator(from_mapping({"duration": seconds, "seed": 9, "profile": profile}))
    tunings = dict(tunings or {})
    if gap_hold is not None:
        tunings = {"ddv": dataclasses.replace(ddv_tuning(), gap_hold=gap_hold),
                   "cyl1": dataclasses.replace(cylinder_tuning(), gap_hold=gap_hold)}
    bank = FilterBank(filters, 1e-3, tunings, implementation=implementation)
    f = bank.filters["ddv"]
    i_dv, i_fc = f.model.state_names.index("viscous_damping"), f.model.state_names.index("coulomb_friction")
    rng = np.random.default_rng(1)
    t, dv, fc = [], [], []
    for k in range(int(seconds * 1000)):
        z = sim.step()
        if thinned[0] <= k * 1e-3 < thinned[1] and rng.integers(keep_one_in) != 0:
            continue
        bank.process(k * 1_000_000, NAMES, z)
        t.append(k * 1e-3)
        dv.append(f.x[i_dv])
        fc.append(f.x[i_fc])
    return {"t": np.array(t), "D_vis": np.array(dv), "F_C": np.array(fc)}, bank


@pytest.mark.parametrize("keep_one_in", [2, 3])
def test_a_thinned_stream_leaves_the_valve_parameters_at_the_truth(keep_one_in):
    trace, bank = _thinned_run(12.0, keep_one_in, gap_hold=None)  # the default tuning
    h = bank.filters["ddv"].health
    assert h.gaps > 300 and h.resets == 0  # gaps predicted across, none long enough to restart
    after = trace["t"] >= 2.0  # past the filter's start
    dv, fc = trace["D_vis"][after], trace["F_C"][after]
    assert np.all(np.abs(dv - D_VIS) < 0.35 * D_VIS), f"D_vis {dv.min():.2f}..{dv.max():.2f} (truth {D_VIS:g})"
    assert np.all(np.abs(fc - F_C) < 0.1 * F_C), f"F_C {fc.min():.2f}..{fc.max():.2f} (truth {F_C:g})"
    assert h.paused_samples > 0.8 * (THINNED[1] - THINNED[0]) * 1000 / keep_one_in  # the span paused


@pytest.mark.parametrize("keep_one_in", [2, 3])
def test_without_the_pause_the_thinned_stream_drives_the_damping_off(keep_one_in):
    """The premise: the test above fails with gap_hold 0 (D_vis 0.0-23.5 N*s/m keeping one in
    two, 0.0-30.3 one in three; truth 20)."""
    trace, _ = _thinned_run(12.0, keep_one_in, gap_hold=0.0)
    dv = trace["D_vis"][trace["t"] >= 2.0]
    assert np.max(np.abs(dv - D_VIS)) > 0.5 * D_VIS


@pytest.mark.parametrize("transient_hold", [0.0, 0.02], ids=["gaps alone", "with the fast-transient pause"])
def test_the_pause_after_gaps_is_the_same_in_the_kernel_and_the_reference(transient_hold):
    """Kernel = reference through a thinned stretch (every counter, states and covariances), also
    where the fast-transient pause runs too (the later end of the two kept): 5 mm steps every
    0.25 s, edges inside the thinned span."""
    tunings = {"ddv": dataclasses.replace(ddv_tuning(), gap_hold=0.02, transient_hold=transient_hold),
               "cyl1": dataclasses.replace(cylinder_tuning(), gap_hold=0.02)}
    runs = [_thinned_run(1.5, 2, gap_hold=None, filters=("ddv", "cyl1"), implementation=impl,
                         thinned=(0.4, 1.0), tunings=tunings, profile=STEPS)[1] for impl in ("compiled", "numpy")]
    for name in ("ddv", "cyl1"):
        c, r = runs[0].filters[name], runs[1].filters[name]
        same_filter(c, r)
        assert c.health.paused_samples == r.health.paused_samples > 0
    if transient_hold > 0:  # the steps' fast transients came within the run (their samples refined)
        assert runs[0].filters["ddv"].health.refined_samples > 0
