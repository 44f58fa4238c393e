"""The two frames of parity_node (actuator_parity.frames): the residual frame is the whole frame
without the raw residuals and their statistics, and the decision stage decides the same from it."""

from __future__ import annotations

import numpy as np

from actuator_parity.frames import ParityFrames
from actuator_parity.generator import frame_names
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator
from fdi_fusion.evidence import Evidence
from fdi_fusion.fusion import FusionCore
from fdi_fusion.pipeline import Pipeline, default_settings


def _scenario() -> dict:
    return {"duration": 1.5, "seed": 3, "profile": {"type": "pilot", "amplitude": 0.01},
            "faults": [{"kind": "sensor_bias", "lane": 2, "magnitude": 0.5, "onset": 0.5}]}


def test_residual_frame_keeps_every_channel_the_decisions_read():
    pipe = Pipeline()
    frames = ParityFrames(pipe.gen)
    whole = frame_names(pipe.gen)
    assert frames.statistics_names == tuple(whole)
    dropped = set(whole) - set(frames.residual_names)
    assert dropped == {c for r in pipe.gen.names for c in (r, f"{r}.mean", f"{r}.var")}
    # order kept, and every alarm flag, level and lane fit is there
    assert list(frames.residual_names) == [n for n in whole if n not in dropped]
    assert all(f"{r}.alarm_mean" in frames.residual_names and f"{r}.alarm_var" in frames.residual_names
               for r in pipe.gen.names)
    # the hardware-redundancy channels (LVDT lanes, coil shares and fits) are there for the
    # evidence, which reads every one of them
    names = frames.residual_names
    idx = {n: k for k, n in enumerate(names)}
    plan = Evidence()._parity_plan(tuple(names))
    read = {k for lane in plan.fit for k in lane[2:]} | {k for lane in plan.coils for k in lane}
    read |= set(Evidence._level_columns(idx).values())
    lanes = {k for k, n in enumerate(names) if n.startswith(("spool_offset.", "spool_fit.", "coil_"))}
    assert len(lanes) == 4 + 16 + 4 + 4 + 16 and lanes <= read, sorted(names[k] for k in lanes - read)


def test_fusion_decides_the_same_from_the_residual_frame_as_from_the_whole_frame():
    """A lane fault: the residual frame (79 channels) and the statistics frame (124) fed to two
    fusion cores give the same decisions, value for value (the values are the same columns)."""
    pipe = Pipeline()
    frames = ParityFrames(pipe.gen)
    sc = from_mapping(_scenario())
    sim = Simulator(sc)
    thin, whole = FusionCore(pipe.core.options), FusionCore(pipe.core.options)
    seen = 0
    for k in range(sc.samples):
        stamp_ns, values = round(k * 1e9 / sc.rate), sim.step()
        s = pipe.gen.process(stamp_ns, MEASUREMENT_CHANNELS, values)
        if s is None:
            continue
        t = stamp_ns * 1e-9
        rv, sv = frames.residual_values(s), frames.statistics_values(s)
        idx = {n: k for k, n in enumerate(frames.statistics_names)}
        np.testing.assert_array_equal(rv, sv[[idx[n] for n in frames.residual_names]])
        thin.update_parity(t, frames.residual_names, rv)
        whole.update_parity(t, frames.statistics_names, sv)
        seen += 1
    assert seen > 1000
    assert thin.decisions and thin.decisions.keys() == whole.decisions.keys()
    for comp, d in thin.decisions.items():
        assert d == whole.decisions[comp]
    assert "spool_sensor2" in thin.decisions
    assert default_settings().parity["statistics_every"] == 20
