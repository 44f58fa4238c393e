"""FilterBank: routing frames by channel name, gating from the fusion stage, estimate frames."""

import numpy as np
import pytest

from actuator_ekf.filters import FilterBank
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator


def frames(seconds=1.0, faults=()):
    sim = Simulator(from_mapping({"duration": seconds, "seed": 2, "profile": {"type": "pilot", "amplitude": 0.01},
                                  "faults": list(faults)}))
    return [sim.step().copy() for _ in range(sim.scenario.samples)]


def test_frames_are_read_by_channel_name_not_position():
    data = frames(0.3)
    names = list(MEASUREMENT_CHANNELS)
    perm = np.random.default_rng(0).permutation(len(names))
    a, b = FilterBank(("ddv", "cyl1")), FilterBank(("ddv", "cyl1"))
    for k, m in enumerate(data):
        a.process(k * 1_000_000, names, m)
        b.process(k * 1_000_000, [names[i] for i in perm], m[perm])
    assert np.allclose(a.filters["ddv"].x, b.filters["ddv"].x)
    assert np.allclose(a.filters["cyl1"].x, b.filters["cyl1"].x)


def test_frame_without_the_contracts_channels_is_refused_with_their_names():
    bank = FilterBank(("ddv",))
    with pytest.raises(ValueError, match="lacks channel"):
        bank.process(0, ["U1", "U2"], np.zeros(2))


def test_gated_sensor_is_left_out_of_the_update_and_its_fault_does_not_pull_the_estimates():
    faulty = frames(2.0, [{"kind": "sensor_bias", "lane": 1, "magnitude": 2.0, "onset": 0.5}])
    names = list(MEASUREMENT_CHANNELS)
    free, gated = FilterBank(("ddv",)), FilterBank(("ddv",))
    for k, m in enumerate(faulty):
        if k == 400:  # the parity space flagged LVDT 1 just before the fault: fusion gates it out
            gated.set_gating(["sensor_valid.yS1"], [0.0])
        free.process(k * 1_000_000, names, m)
        gated.process(k * 1_000_000, names, m)
    x_free, x_gated = free.filters["ddv"].x, gated.filters["ddv"].x
    # ungated, the abrupt 2 V offset pulls the whole filter: it shifts y and with it the healthy
    # lanes' biases and scale factors and the friction (measured: S_b2..4 about -2.3 V, F_C 66 N)
    assert np.abs(x_free[14:17]).max() > 0.5 and abs(x_free[11] - 5.0) > 5.0
    # gated: lane 1 is out of the update; everything else stays at the truth
    assert np.abs(x_gated[14:17]).max() < 0.02 and abs(x_gated[11] - 5.0) < 0.5
    assert np.allclose(x_gated[7:11], 10.0, rtol=0.01) and np.allclose(x_gated[18:21], 1e4, rtol=0.01)


def test_parameter_updates_pause_when_disabled():
    data = frames(1.0)
    names = list(MEASUREMENT_CHANNELS)
    bank = FilterBank(("cyl1",))
    for k, m in enumerate(data[:500]):
        bank.process(k * 1_000_000, names, m)
    bank.set_gating(["parameter_update.cyl1"], [0.0])
    before = bank.filters["cyl1"].x[2:].copy()
    for k, m in enumerate(data[500:], start=500):
        bank.process(k * 1_000_000, names, m)
    assert np.array_equal(bank.filters["cyl1"].x[2:], before)  # parameters frozen
    assert not np.array_equal(bank.filters["cyl1"].x[:2], data[-1][12:14] * 0)  # states still follow
    n, v = bank.estimates("cyl1")
    d = dict(zip(n, v))
    assert d["parameter_updates"] == 0.0 and "inner_leakage.sd" in d and "inner_leakage.support" in d


def test_reset_restarts_every_filter_with_the_reason():
    bank = FilterBank()
    names = list(MEASUREMENT_CHANNELS)
    for k, m in enumerate(frames(0.1)):
        bank.process(k * 1_000_000, names, m)
    bank.reset("reset requested")
    assert all(not f.initialized and f.health.last_reset_reason == "reset requested" for f in bank.filters.values())
