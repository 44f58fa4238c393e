"""The EKF alone while the parity space is out (parity_node killed or never started).

fusion_node's coupling core orders the EKF frames against the residual stream; without residual
frames they used to wait for ever (the core saw nothing at all, and the queue grew by 150 frames
a second). Now they flow after ``parity_wait`` s of the clock, the core takes the parity space
as out after ``stale_after`` s of sample time, drops its symptoms and decides with the EKF's
(:func:`fdi_fusion.signatures.without_parity`). Emulated here with the offline pipeline's cores,
the residual frames cut at a sample and the coupling's clock injected, as fusion_node runs them.
"""

from __future__ import annotations

import dataclasses

import pytest

from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion import settings
from fdi_fusion.catalog import lane_of
from fdi_fusion.pipeline import Pipeline, default_settings
from fdi_fusion.signatures import check_table, signature_table, without_parity
from fdi_fusion.symptoms import Method, lane_offset, lvdt_bias


def _run(fault: dict, parity_until: float, seconds: float = 8.0, event_driven: bool = True) -> Pipeline:
    """The pipeline on a pilot with ``fault``; no residual frame after ``parity_until`` s; the
    coupling's clock is the sample time and ``waiting()`` is called every 0.1 s (fusion_node)."""
    sim = Simulator(from_mapping({"duration": seconds, "seed": 4, "profile": {"type": "pilot", "amplitude": 0.01},
                                  "faults": [fault]}))
    options = settings.fusion_options(default_settings().fusion)
    pipe = Pipeline(fusion=dataclasses.replace(options, event_driven=event_driven))
    now = [0.0]
    pipe.coupling.clock = lambda: now[0]
    process = pipe.gen.process

    def cut(stamp_ns, names, values):
        s = process(stamp_ns, names, values)  # the generator keeps running: only its output is lost
        return s if stamp_ns < parity_until * 1e9 else None

    pipe.gen.process = cut
    for k in range(round(seconds * 1000)):
        now[0] = k * 1e-3
        pipe.feed(k * 1_000_000, MEASUREMENT_CHANNELS, sim.step())
        if k % 100 == 99:
            pipe._apply(pipe.coupling.waiting())
    return pipe


@pytest.mark.parametrize("event_driven", [True, False])
def test_without_residual_frames_the_ekf_alone_decides_an_lvdt_bias(event_driven):
    pipe = _run({"kind": "sensor_bias", "lane": 2, "magnitude": 0.3, "onset": 3.0}, parity_until=2.0,
                event_driven=event_driven)
    core, c = pipe.core, pipe.coupling
    assert c.parity_timeouts == 1 and c.waiting_frames == 0
    assert core.parity_out() and core.stale() == ["parity"]
    assert core.t == pytest.approx(8.0, abs=0.05)  # the EKF frames reached the core to the end
    assert set(core.decisions) == {"spool_sensor2"}
    d = core.decisions["spool_sensor2"]
    assert d.fault_class == "sensor_bias" and d.methods == "ekf"
    assert d.magnitude == pytest.approx(0.3, rel=0.2)
    assert 3.0 < d.isolated_at < 5.0
    assert (d.isolated_at, d.magnitude) == (pytest.approx(3.539), pytest.approx(0.27137, rel=1e-4))  # both cores


def test_an_lvdt_located_by_its_offset_is_classified_by_the_ekf_once_the_parity_space_is_out():
    """A 10 % scale on LVDT 2: its offset names the sensor 51 ms after the onset, class unresolved
    (the provisional class gates nothing); the residual frames stop 0.3 s after the onset, and the
    DDV filter's S_kf resolves the class alone. With the sensor's own provisional decision counted
    as a first fault pulling the filter (e3a816a), the EKF row was held back for good."""
    pipe = _run({"kind": "sensor_scale", "lane": 2, "magnitude": 0.1, "onset": 3.0}, parity_until=3.3)
    assert pipe.core.parity_out() and set(pipe.core.decisions) == {"spool_sensor2"}
    d = pipe.core.decisions["spool_sensor2"]
    assert d.fault_class == "sensor_scale" and d.methods == "ekf"
    assert 3.0 < d.isolated_at < 3.3 < d.classified_at < 6.0  # located by the parity space, classified by the EKF
    assert d.magnitude == pytest.approx(0.1, rel=0.25)  # the scale's own size, not the offset's volts


def test_a_healthy_run_without_residual_frames_decides_nothing():
    pipe = _run({"kind": "sensor_bias", "lane": 2, "magnitude": 0.0, "onset": 3.0}, parity_until=2.0)
    assert pipe.coupling.parity_timeouts == 1 and pipe.core.parity_out()
    assert pipe.core.decisions == {}


def test_the_table_without_parity_drops_only_the_confirmations_of_ekf_tests():
    rows = signature_table()
    out = without_parity(rows)
    assert check_table(out) == []
    changed = [(a, b) for a, b in zip(rows, out) if a is not b]
    assert [b.fault_class for _, b in changed] == ["sensor_bias"] * 4
    for a, b in changed:
        j = lane_of(a.component)
        assert a.required - b.required == {lane_offset(j)} and lvdt_bias(j) in b.required
        assert all(s.method is Method.EKF for s in b.required)
