"""Fault detection and isolation on the nonlinear simulated plant (seeded, each fault 1 s, Fig. 3)."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_parity.tools.parity_report import PILOT, fault_scenario, reaction, run


@pytest.fixture(scope="module")
def table_run():
    sc, windows = fault_scenario(seed=23)
    return run(sc), dict(windows)


def test_structured_nonlinear_residuals_isolate_the_additive_and_resistance_faults(table_run):
    """Table 1 signatures: each fault a different pattern over the three structured residuals."""
    tr, onset = table_run
    sig = {f: tuple(bool(reaction(tr, f"nonlinear.{r}", onset[f])) for r in
                    ("u_independent", "yx_independent", "yi_independent")) for f in ("f_R", "f_u", "f_yi", "f_yx")}
    assert sig["f_yi"] == (True, True, False)  # y_i independent residual does not see it
    assert sig["f_yx"] == (True, False, True)  # y_x independent residual does not see it
    assert sig["f_R"][0] is False and sig["f_u"][0] is False  # U independent: input-side faults unseen
    assert len({sig["f_yi"], sig["f_yx"], sig["f_R"]}) == 3


def test_secondary_fault_levels_approximate_the_injected_faults(table_run):
    tr, onset = table_run
    at = {f: int(np.searchsorted(tr.t, onset[f] + 0.999)) for f in onset}
    # f_R: +30 % on every coil = +3 ohm of the equivalent coil; f_yi: 0.1 A on lane 1 = 25 mA mean
    # (R is a parametric fault: its level comes from a regression on the current and is biased
    # high by the friction; 3.0-5.0 ohm over seeds 21-24, docs/parity.md)
    assert tr.level[at["f_R"], 0] == pytest.approx(3.0, rel=0.7)
    assert tr.level[at["f_yi"], 3] == pytest.approx(0.025, rel=0.25)
    assert tr.level[at["f_u"], 2] == pytest.approx(0.5, rel=0.25)  # 2 V on one coil = 0.5 V U_eq


def test_no_alarm_between_the_faults(table_run):
    tr, _ = table_run
    healthy = (tr.t > 0.5) & (tr.t < 2.0)
    assert not (tr.alarm_mean[healthy] | tr.alarm_var[healthy]).any()


def test_set_of_models_locates_coil_and_sensor_faults_per_lane():
    """Fig. 9: coil 2 raises only lane 2's residual; spool sensor 1 every lane's but lane 1's."""
    sc = {"duration": 5.0, "seed": 24, "profile": PILOT,
          "faults": [{"kind": "coil_resistance", "lane": 2, "magnitude": 0.5, "onset": 1.0, "duration": 1.0},
                     {"kind": "spool_sensor", "lane": 1, "magnitude": 2e-5, "onset": 3.0, "duration": 1.0}]}
    tr = run(sc)
    sel = (tr.t >= 1.0) & (tr.t < 2.0)
    coil = [float(np.mean(tr.var[sel, tr.column(f"set_of_models.lane{j}")])) for j in range(1, 5)]
    assert reaction(tr, "set_of_models.lane2", 1.0)
    assert coil[1] > 3.0 * max(coil[0], coil[2], coil[3]), coil  # located to coil 2
    sensor = [bool(reaction(tr, f"set_of_models.lane{j}", 3.0)) for j in range(1, 5)]
    assert sensor == [False, True, True, True]


def test_nonlinear_residual_is_quieter_than_the_linear_one_on_the_nonlinear_plant():
    tr = run({"duration": 6.0, "seed": 33, "profile": {**PILOT, "amplitude": 0.015}})
    ok = tr.t > 0.5
    lin = np.nanmean(tr.var[ok, tr.column("primary.u_independent")])
    nl = np.nanmean(tr.var[ok, tr.column("nonlinear.u_independent")])
    assert nl < lin


def test_ten_healthy_minutes_raise_no_alarm():
    """The default thresholds (P_fa 1e-7 per sample, calibrated on other seeds) stay silent."""
    tr = run({"duration": 600.0, "seed": 51, "profile": PILOT})
    ok = tr.t > 0.5
    alarms = {n: int((tr.alarm_mean[ok, j] | tr.alarm_var[ok, j]).sum()) for j, n in enumerate(tr.names)}
    assert sum(alarms.values()) == 0, {n: a for n, a in alarms.items() if a}
