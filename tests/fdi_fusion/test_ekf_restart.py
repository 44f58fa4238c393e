"""A restarted EKF (ekf_node killed and started again, or back after a gap) warms up again: its
first estimates, from its initial state, are no evidence (a fresh-clone CI run had decided a
false valve_friction from them in the fusion graph test's healthy run)."""

from __future__ import annotations

import pytest

from fdi_fusion.fusion import FusionCore

PERIOD = 0.02  # s: ekf_node's estimate frames at 50 Hz


def _frame(base: dict[str, float], accepted: int, friction_factor: float = 1.0) -> tuple[list[str], list[float]]:
    d = dict(base)
    d["accepted"] = float(accepted)
    d["coulomb_friction"] *= friction_factor
    d["coulomb_friction.sd"] = 0.01 * d["coulomb_friction"]
    d["coulomb_friction.support"] = 1.0
    return list(d), list(d.values())


def _feed(core: FusionCore, base: dict[str, float], t0: float, seconds: float, accepted0: int,
          friction_factor: float) -> int:
    """DDV frames every 20 ms from ``t0``; returns the next ``accepted`` count."""
    accepted = accepted0
    for k in range(round(seconds / PERIOD)):
        accepted += round(PERIOD * 1000)
        core.update_ekf("ddv", t0 + k * PERIOD, *_frame(base, accepted, friction_factor))
    return accepted


def test_a_converged_filter_seeing_high_friction_decides_it(ddv_frame):
    """The premise of the tests below: the same frames from a filter past its warm-up decide."""
    core = FusionCore()
    n = _feed(core, ddv_frame, 0.0, 2.0, 0, 1.0)
    assert core.decisions == {}
    _feed(core, ddv_frame, 2.0, 0.8, n, 4.0)
    assert core.decisions["valve"].fault_class == "valve_friction"


@pytest.mark.parametrize("how", ["new process", "gap", "stamps back"])
def test_a_restarted_filter_warms_up_again(how, ddv_frame):
    core = FusionCore()
    n = _feed(core, ddv_frame, 0.0, 2.0, 0, 1.0)
    # the new filter's transient (friction 4x, for 0.8 s: inside the DDV warm-up of 1 s)
    restart_t, accepted = {"new process": (2.0, 0), "gap": (3.5, n), "stamps back": (1.0, n)}[how]
    n = _feed(core, ddv_frame, restart_t, 0.8, accepted, 4.0)
    n = _feed(core, ddv_frame, restart_t + 0.8, 3.0, n, 1.0)
    assert core.decisions == {}, {c: d.fault_class for c, d in core.decisions.items()}


def test_a_fault_the_restarted_filter_still_sees_after_its_warm_up_is_decided(ddv_frame):
    core = FusionCore()
    _feed(core, ddv_frame, 0.0, 2.0, 0, 1.0)
    _feed(core, ddv_frame, 2.0, 2.0, 0, 4.0)  # a new ekf_node, friction high throughout
    d = core.decisions["valve"]
    assert d.fault_class == "valve_friction"
    assert d.detected_at >= 2.0 + core.options.ekf_warmup["ddv"]  # its transient left nothing behind


def _after_a_reset(core: FusionCore, base: dict[str, float], over_a_gap: bool) -> dict:
    """2 s of a converged filter, then the same filter restarted from its initial state within
    the run (``resets`` up; ``gaps`` up too when a measurement gap made it): its transient (friction
    4x for 0.8 s) after 0.3 s without frames, then 3 s of healthy frames."""
    n = _feed(core, base, 0.0, 2.0, 0, 1.0)
    restarted = dict(base, resets=base.get("resets", 0.0) + 1, gaps=base.get("gaps", 0.0) + float(over_a_gap))
    n = _feed(core, restarted, 2.3, 0.8, n, 4.0)
    _feed(core, restarted, 3.1, 3.0, n, 1.0)
    return {c: d.fault_class for c, d in core.decisions.items()}


def test_a_filter_restarted_over_a_short_gap_warms_up_again(ddv_frame):
    """A gap of 50 ms to stale_after (1 s) restarts the filter in ekf_node (max_gap): its frames
    keep their order and their accepted count grows, so only its resets and gaps counts say so.
    A restarted ekf_node starved under load lost 331-725 ms of its replayed history that way
    (tests/integration/restart_stall_probe.sh, 2026-12-24)."""
    assert _after_a_reset(FusionCore(), ddv_frame, over_a_gap=True) == {}


def test_a_restart_without_a_gap_is_no_new_warm_up(ddv_frame):
    """A gating restart (the fusion's own, its ekf_settle applies) or a diverged filter: the
    warm-up does not start again, and what the filter then sees for 0.8 s is decided."""
    assert _after_a_reset(FusionCore(), ddv_frame, over_a_gap=False) == {"valve": "valve_friction"}


def test_a_filter_fed_a_thinned_stream_warms_up_again_after_each_gap(ddv_frame):
    """Gaps under max_gap (no restart in ekf_node: it predicts across them with the input held)
    count as a restart of the warm-up too: an ekf_node restarted under load took every second or
    third sample for 2 s, and a DDV filter so fed decided a false valve friction (fresh clone,
    2026-12-24). Here the friction estimate is 4x while each frame brings a gap, for 1.6 s (past
    the DDV warm-up of 1 s); nothing is decided, and once the stream is whole again a fault the
    filter still sees is decided after a warm-up."""
    core = FusionCore()
    n = _feed(core, ddv_frame, 0.0, 2.0, 0, 1.0)
    gaps = ddv_frame.get("gaps", 0.0)
    for k in range(round(1.6 / PERIOD)):
        gaps += 1.0
        n += 7  # a third of the samples
        core.update_ekf("ddv", 2.0 + k * PERIOD, *_frame(dict(ddv_frame, gaps=gaps), n, 4.0))
    assert core.decisions == {}, {c: d.fault_class for c, d in core.decisions.items()}
    _feed(core, dict(ddv_frame, gaps=gaps), 3.6, 2.0, n, 4.0)  # whole again, the friction still high
    d = core.decisions["valve"]
    assert d.fault_class == "valve_friction" and d.detected_at >= 3.6 + core.options.ekf_warmup["ddv"]


@pytest.mark.parametrize("parameter, component_class", [("coulomb_friction", "valve_friction"),
                                                        ("viscous_damping", "damping")])
def test_a_diverged_filter_decides_no_valve_fault(parameter, component_class, ddv_frame):
    """A DDV filter whose innovations are far out (its fast NIS test active) decides no valve
    fault from its estimates: a restarted ekf_node fed a thinned stream came out of it diverged
    (NIS 13-1000 per update) with a friction estimate 3-5 times nominal and a small sd, and a
    false valve friction followed (two cores kept busy, 2026-12-24; the same frames replayed into
    the core gave the same decision). Once the filter explains the data again, it decides."""
    core = FusionCore()
    n = _feed(core, ddv_frame, 0.0, 2.0, 0, 1.0)
    high = dict(ddv_frame, **{parameter: 4.0 * ddv_frame[parameter], f"{parameter}.sd": 0.01 * ddv_frame[parameter],
                              f"{parameter}.support": 1.0})
    diverged = dict(high, nis=200.0)  # per update, the DDV filter's 8 outputs: far out
    for k in range(round(1.5 / PERIOD)):
        n += 20
        core.update_ekf("ddv", 2.0 + k * PERIOD, *_frame(dict(diverged, accepted=n), n))
    assert core.decisions == {}, {c: d.fault_class for c, d in core.decisions.items()}
    for k in range(round(1.5 / PERIOD)):
        n += 20
        core.update_ekf("ddv", 3.5 + k * PERIOD, *_frame(dict(high, accepted=n), n))
    assert core.decisions["valve"].fault_class == component_class
