"""The compiled step (kernels.step) and the compiled bank (kernels.bank_process) equal the numpy
reference on the paths around the numerics: stamps (duplicated, reordered, gaps predicted across,
gaps that restart the filter), non-finite samples, a reset mid-run, gating changes mid-run (an
output out, all outputs out, parameter updates paused), a NaN in an LVDT lane (the bank's Python
fallback), a diverging filter (NIS reset) and a covariance that lost definiteness.

States, covariances, NIS, stamps, counters and reset reasons are compared at every sample.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import FRAME, same_filter

from actuator_ekf.estimator import ParameterEKF
from actuator_ekf.filters import FILTERS, FilterBank
from actuator_ekf.models import CylinderFilterModel, DdvFilterModel
from actuator_ekf.tuning import cylinder_tuning, ddv_tuning, default_tunings
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

NAMES = list(MEASUREMENT_CHANNELS)


def _frames(seconds: float, seed: int = 5, faults=()) -> list[np.ndarray]:
    sim = Simulator(from_mapping({"duration": seconds, "seed": seed, "faults": list(faults),
                                  "profile": {"type": "pilot", "amplitude": 0.01}}))
    return [sim.step().copy() for _ in range(int(seconds * 1000))]


def _stamps(n: int) -> list[int]:
    """1 ms stamps with a duplicate, a backward stamp, short gaps (predicted across in several
    steps) and one long gap (a restart)."""
    out, t = [], 0
    for k in range(n):
        if k == 300:
            out.append(t)  # duplicate of the last stamp
            continue
        if k == 301:
            out.append(t - 2_000_000)  # backward
            continue
        t += {500: 3_500_000, 800: 2_000_000, 1200: 7_300_000, 1700: 120_000_000}.get(k, 1_000_000)
        out.append(t)
    return out


@pytest.mark.parametrize("kind,every", [("ddv", 1), ("ddv", 5), ("cyl", 1), ("cyl", 2)])
def test_step_kernel_equals_reference_on_stamps_resets_and_gating(kind, every):
    frames = _frames(2.5)
    model, tuning = (DdvFilterModel, ddv_tuning) if kind == "ddv" else (CylinderFilterModel, cylinder_tuning)
    filters = []
    for impl in ("compiled", "numpy"):
        t = tuning()
        t.update_every = every
        filters.append(ParameterEKF(model(), t, 1e-3, implementation=impl))
    m = filters[0].m
    for k, (stamp, v) in enumerate(zip(_stamps(len(frames)), frames)):
        z, u = FRAME.ddv(v) if kind == "ddv" else FRAME.cylinder(v, 1, FRAME.spool_position(v))
        if k in (400, 401):
            z = z.copy()
            z[1] = np.nan if k == 400 else np.inf
        if k == 402:
            u = u.copy()
            u[0] = np.nan
        for f in filters:
            if k == 600:
                f.reset("reset requested")
            if k == 900:  # an output out, parameter updates paused
                valid = np.ones(m, dtype=bool)
                valid[-1] = False
                f.output_valid = valid
                f.parameters_enabled = False
            if k == 1000:  # no output at all: prediction only
                f.output_valid = np.zeros(m, dtype=bool)
            if k == 1100:
                f.output_valid = np.ones(m, dtype=bool)
                f.parameters_enabled = True
        used = [f.step(stamp, z, u) for f in filters]
        assert used[0] == used[1], k
        same_filter(*filters)
    h = filters[0].health
    assert h.rejected_nonfinite == 3 and h.dropped_stamps == 2 and h.gaps >= 4 and h.resets == 2
    assert "gap of 120.0 ms" in h.last_reset_reason


def test_step_kernel_equals_reference_when_the_filter_diverges_or_loses_definiteness():
    """A cylinder filter that believes its sensors far too much: the NIS test resets it (several
    times); then a covariance with a negative variance is reset by the definiteness check."""
    frames = _frames(3.0, seed=8, faults=[{"kind": "inner_leakage", "magnitude": 30.0, "onset": 0.5}])
    filters = []
    for impl in ("compiled", "numpy"):
        t = cylinder_tuning()
        t.measurement_sd = t.measurement_sd * 1e-3
        t.nis_window, t.nis_persist = 50, 0.1
        filters.append(ParameterEKF(CylinderFilterModel(), t, 1e-3, implementation=impl))
    for k, v in enumerate(frames):
        z, u = FRAME.cylinder(v, 1, FRAME.spool_position(v))
        if k == 2500:
            for f in filters:
                f.ekf.P[3, 3] = -1.0
        assert filters[0].step(k * 1_000_000, z, u) == filters[1].step(k * 1_000_000, z, u)
        same_filter(*filters)
    reasons = filters[0].health.reasons
    assert any("the filter diverged" in r for r in reasons)
    assert any(r.startswith("covariance lost positive definiteness") for r in reasons)


def test_bank_kernel_equals_reference_frame_by_frame():
    """FilterBank.process in one kernel call = the Python loop: channel lookup, spool median of
    the valid LVDTs (even and odd counts), excitations, stamps, gating and resets mid-run, a NaN in
    a DDV output and in a valid LVDT lane (the Python fallback)."""
    frames = _frames(2.5, seed=4, faults=[{"kind": "coil_short", "lane": 2, "magnitude": 0.4, "onset": 1.0}])
    banks = [FilterBank(FILTERS, 1e-3, default_tunings(), implementation=impl) for impl in ("compiled", "numpy")]
    yS2, i3 = NAMES.index("yS2"), NAMES.index("i3")
    for k, (stamp, v) in enumerate(zip(_stamps(len(frames)), frames)):
        if k in (350, 1300):
            v = v.copy()
            v[yS2 if k == 350 else i3] = np.nan
        for b in banks:
            if k == 700:  # one LVDT out: three lanes, odd median; cylinder 2 paused
                b.set_gating(["sensor_valid.yS4", "parameter_update.cyl2"], [0.0, 0.0])
            if k == 750:  # two out: even median
                b.set_gating(["sensor_valid.yS1"], [0.0])
            if k == 1000:
                b.set_gating(["sensor_valid.yS1", "sensor_valid.yS4", "parameter_update.cyl2"], [1.0, 1.0, 1.0])
            if k == 1400:
                b.reset("reset requested")
            if k == 1450:
                b.filters["ddv"].reset("sensor gated by the parity space")
        used = [b.process(stamp, NAMES, v) for b in banks]
        assert used[0] == used[1], k
        assert banks[0].stamp_ns == banks[1].stamp_ns
        for name in FILTERS:
            same_filter(banks[0].filters[name], banks[1].filters[name])
            ec, er = banks[0].excitation[name], banks[1].excitation[name]
            # (a NaN LVDT sample makes the cylinders' excitation NaN from then on, in both)
            assert np.array_equal([ec.mean, ec.var, ec.started], [er.mean, er.var, er.started], equal_nan=True)
    for name in FILTERS:
        nc, vc = banks[0].estimates(name)
        nr, vr = banks[1].estimates(name)
        assert nc == nr and np.allclose(vc, vr, rtol=1e-9, equal_nan=True)
    assert banks[0].filters["ddv"].health.rejected_nonfinite == 2  # the NaN LVDT and the NaN current
    # (the cylinders: whatever Python's sorted() makes of the NaN lane; here a NaN median, rejected)
    assert banks[0].filters["cyl1"].health.rejected_nonfinite == banks[1].filters["cyl1"].health.rejected_nonfinite


@pytest.mark.parametrize("filters", [("cyl1",), ("ddv",), ("cyl2", "ddv")])
def test_bank_kernel_with_a_subset_of_the_filters(filters):
    frames = _frames(0.5, seed=6)
    banks = [FilterBank(filters, 1e-3, default_tunings(), implementation=impl) for impl in ("compiled", "numpy")]
    assert list(banks[0].filters) == list(filters) == list(banks[0].excitation)
    for k, v in enumerate(frames):
        assert banks[0].process(k * 1_000_000, NAMES, v) == banks[1].process(k * 1_000_000, NAMES, v)
    for name in filters:
        same_filter(banks[0].filters[name], banks[1].filters[name])
        assert banks[0].excitation[name].value == banks[1].excitation[name].value


def test_bank_refuses_a_frame_whose_values_do_not_match_the_names():
    bank = FilterBank()
    with pytest.raises(ValueError, match="values for"):
        bank.process(0, NAMES, np.zeros(len(NAMES) - 1))
