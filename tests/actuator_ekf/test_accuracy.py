"""What the EKF must show on seeded simulations (issue 3): healthy accuracy, plant faults
diagnosed quantitatively, bounded variance in a quiet hold. Figures measured by these runs are
quoted in docs/ekf.md."""

import numpy as np
import pytest
from helpers import run

from actuator_ekf.models import DDV_ESTIMATED

PILOT = {"type": "pilot", "amplitude": 0.01}
I = {n: 7 + k for k, n in enumerate(DDV_ESTIMATED)}


def truth(rec, name):
    return np.array([t[f"ddv.{name}"] for t in rec["truth"]])


@pytest.fixture(scope="module")
def healthy():
    rec, fd, fc = run({"duration": 4.0, "seed": 3, "profile": PILOT}, every=50)
    return rec, fd, fc


def test_healthy_coil_resistances_within_1_percent_after_2_s(healthy):
    rec, fd, _ = healthy
    late = rec["t"] >= 2.0
    for j in range(1, 5):
        est = rec["xd"][late, I[f"coil_resistance_{j}"]]
        assert np.all(np.abs(est / truth(rec, f"coil_resistance_{j}")[late] - 1) < 0.01)
    assert fd.health.resets == 0


def test_healthy_friction_within_10_percent(healthy):
    rec, _, _ = healthy
    late = rec["t"] >= 2.0
    est = rec["xd"][late, I["coulomb_friction"]]
    assert np.all(np.abs(est / truth(rec, "coulomb_friction")[late] - 1) < 0.10)


@pytest.mark.xfail(strict=True, reason="measured: D_vis 23-24 +- 5 N s/m against 20 (+18 %) under the pilot "
                                       "profile, where spool speeds of a few mm/s leave D_vis hidden behind the "
                                       "back-EMF damping and the friction knee (docs/ekf.md, observability)")
def test_healthy_viscous_damping_within_10_percent(healthy):
    rec, _, _ = healthy
    late = rec["t"] >= 2.0
    est = rec["xd"][late, I["viscous_damping"]]
    assert np.all(np.abs(est / truth(rec, "viscous_damping")[late] - 1) < 0.10)


def test_healthy_sensor_biases_and_scale_factors_within_1_percent_of_full_scale(healthy):
    rec, _, _ = healthy
    late = rec["t"] >= 2.0
    for j in range(1, 5):
        assert np.all(np.abs(rec["xd"][late, I[f"sensor_bias_{j}"]]) < 0.1)  # 1 % of 10 V
        scale = rec["xd"][late, I[f"sensor_scale_{j}"]]
        assert np.all(np.abs(scale / 1e4 - 1) < 0.01)


def test_healthy_cylinder_parameters_within_stated_tolerances(healthy):
    rec, _, fc = healthy
    late = rec["t"] >= 2.0
    x = rec["xc"][late]
    assert np.all(np.abs(x[:, 3] / 0.0294 - 1) < 0.02)  # flow coefficient 2 %
    assert np.all(np.abs(x[:, 4] / 1e9 - 1) < 0.15)  # bulk modulus 15 %
    assert np.all(np.abs(x[:, 5:9] - 2e-5) < 2e-6)  # overlaps within 2 um (10 %)
    assert np.all((x[:, 2] > 0.3e-13) & (x[:, 2] < 3e-13))  # healthy leakage: within a factor 3
    assert fc.health.resets == 0


def first_within(rec, col, target, tol, after, which="xd"):
    """Time from `after` until the estimate stays within tol of target."""
    x = rec[which][:, col]
    ok = np.abs(x / target - 1) < tol
    t = rec["t"]
    for k in range(len(t)):
        if t[k] >= after and ok[k:].all():
            return t[k] - after
    return None


def test_inner_leakage_x10_is_estimated_fig2():
    rec, _, fc = run({"duration": 9.0, "seed": 3, "profile": PILOT,
                      "faults": [{"kind": "inner_leakage", "lane": 1, "magnitude": 10.0, "onset": 5.0}]},
                     ddv=False, every=50)
    delay = first_within(rec, 2, 1e-12, 0.20, 5.0, which="xc")
    assert delay is not None and delay < 5.0, delay  # measured 0.05 s to stay within 20 % (to 9 s)


def ddv_fault_run(fault: dict, seed: int, duration: float = 3.0):
    """DDV filter on a pilot run with one fault from t = 1.5 s, estimates every 20 ms."""
    rec, _, _ = run({"duration": duration, "seed": seed, "profile": PILOT, "faults": [dict(fault, onset=1.5)]},
                    cyl=False, every=20)
    return rec


def test_coil_short_is_estimated_quantitatively():
    rec = ddv_fault_run({"kind": "coil_short", "lane": 2, "magnitude": 0.5}, seed=4)
    delay = first_within(rec, I["coil_resistance_2"], 5.0, 0.10, 1.5)
    assert delay is not None and delay < 0.5, delay
    late = rec["t"] > 2.5
    for j in (1, 3, 4):  # the healthy coils stay put
        assert np.all(np.abs(rec["xd"][late, I[f"coil_resistance_{j}"]] / 10.0 - 1) < 0.02)


def test_friction_x3_is_estimated_quantitatively():
    rec = ddv_fault_run({"kind": "valve_friction", "magnitude": 3.0}, seed=5, duration=4.0)
    delay = first_within(rec, I["coulomb_friction"], 15.0, 0.10, 1.5)
    assert delay is not None and delay < 2.0, delay


def test_sensor_bias_fault_is_estimated_on_its_lane():
    rec = ddv_fault_run({"kind": "sensor_bias", "lane": 1, "magnitude": 0.5}, seed=6)
    delay = first_within(rec, I["sensor_bias_1"], 0.5, 0.10, 1.5)
    assert delay is not None and delay < 1.0, delay
    late = rec["t"] > 2.5
    for j in (2, 3, 4):
        assert np.all(np.abs(rec["xd"][late, I[f"sensor_bias_{j}"]]) < 0.05)


def test_quiet_hold_keeps_variances_bounded_and_estimates_within_3_sigma():
    rec, fd, fc = run({"duration": 33.0, "seed": 7,
                       "profile": [{"type": "pilot", "duration": 3.0, "amplitude": 0.01},
                                   {"type": "hold", "duration": 30.0, "value": 0.0}]}, every=500)
    hold = rec["t"] > 3.0
    nodata = fd.p_nodata * fd.scale[fd.nd:] ** 2  # eq. 9 steady variance (physical units)
    var = rec["sd"][hold, 7:] ** 2
    # eq. 9 without any measurement, from the variance at the start of the hold:
    # P(k) = a^2k P(0) + nodata (1 - a^2k); measurements can only keep it lower
    a2k = (1 - 1e-3 / fd.tuning.t_para) ** (2 * (rec["t"][hold] - rec["t"][hold][0]) / 1e-3)
    start = var[0]
    envelope = a2k[:, None] * np.maximum(start, nodata) + (1 - a2k[:, None]) * nodata
    assert np.all(var <= envelope * 1.001)
    assert np.all(var[-1] <= np.maximum(nodata, start) * 1.001)  # bounded: no growth without excitation
    for name in ("coil_resistance_1", "coil_resistance_2", "coil_resistance_3", "coil_resistance_4",
                 "coulomb_friction", "sensor_bias_1", "sensor_scale_1"):
        err = rec["xd"][hold, I[name]] - truth(rec, name)[hold]
        assert np.all(np.abs(err) <= 3 * rec["sd"][hold, I[name]]), name
    assert fd.health.resets == 0 and fc.health.resets == 0
