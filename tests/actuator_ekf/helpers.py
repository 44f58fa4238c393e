"""Shared helpers of the EKF tests: seeded simulations run through the filters."""

from __future__ import annotations

import numpy as np

from actuator_ekf.estimator import ParameterEKF
from actuator_ekf.frames import FrameMap
from actuator_ekf.models import CylinderFilterModel, DdvFilterModel
from actuator_ekf.tuning import cylinder_tuning, ddv_tuning
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

FRAME = FrameMap(MEASUREMENT_CHANNELS)


def run(scenario: dict, ddv: bool = True, cyl: bool = True, every: int = 100):
    """Simulate and filter; returns (times, ddv estimates, ddv sd, cyl estimates, cyl sd, truth, filters)."""
    sc = from_mapping(scenario)
    sim = Simulator(sc)
    fd = ParameterEKF(DdvFilterModel(), ddv_tuning(), 1.0 / sc.rate) if ddv else None
    fc = ParameterEKF(CylinderFilterModel(), cylinder_tuning(), 1.0 / sc.rate) if cyl else None
    rec = {"t": [], "xd": [], "sd": [], "xc": [], "sc": [], "truth": []}
    for k in range(sc.samples):
        m = sim.step()
        stamp = round(k * 1e9 / sc.rate)
        if fd:
            z, u = FRAME.ddv(m)
            fd.step(stamp, z, u)
        if fc:
            z, u = FRAME.cylinder(m, 1, FRAME.spool_position(m))
            fc.step(stamp, z, u)
        if k % every == every - 1:
            rec["t"].append((k + 1) / sc.rate)
            rec["xd"].append(fd.x.copy() if fd else None)
            rec["sd"].append(fd.sd.copy() if fd else None)
            rec["xc"].append(fc.x.copy() if fc else None)
            rec["sc"].append(fc.sd.copy() if fc else None)
            rec["truth"].append(dict(zip(*sim.ground_truth())))
    out = {k: (np.array(v) if k in ("t", "xd", "sd", "xc", "sc") and v and v[0] is not None else v)
           for k, v in rec.items()}
    return out, fd, fc
