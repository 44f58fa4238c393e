"""Compiled (numba) twins of the physics: :mod:`.ddv`, :mod:`.cylinder`, :mod:`.plant`, and of
the validated intake's value check (:mod:`.ranges`).

The numpy modules :mod:`actuator_sim.ddv`, :mod:`actuator_sim.cylinder`, :mod:`actuator_sim.plant`
stay the definition (readable, with the paper's equations); the kernels repeat them for the hot
paths of the simulator and the EKF and are held equal to them by tests/actuator_sim/test_kernels.py.
Still one source of physics: no other package writes the model again, they call these.

numba compiles each kernel the first time it is called and keeps the machine code in its cache
(``NUMBA_CACHE_DIR``, set by ros2_ws/env.sh); ``ros2_ws/setup.sh`` calls :func:`warm` of every
package's kernels so that no node waits for the compiler at its first sample.
"""

from __future__ import annotations

import numpy as np

from ..channels import MEASUREMENT_CHANNELS
from ..parameters import CYLINDER, DDV
from . import cylinder, ddv, plant, ranges, sample


def check_layout() -> None:
    """The kernels read parameter vectors by position: refuse to run if the order changed."""
    for spec, kernel in ((DDV, ddv), (CYLINDER, cylinder)):
        if tuple(spec.names) != kernel.LAYOUT:
            raise RuntimeError(f"actuator_sim.kernels.{kernel.__name__.rsplit('.', 1)[1]}: parameter order changed "
                               f"({spec.names} != {kernel.LAYOUT}); update the kernel's indices and LAYOUT")
    if tuple(MEASUREMENT_CHANNELS) != sample.LAYOUT:
        raise RuntimeError("actuator_sim.kernels.sample: measurement channel order changed; update its LAYOUT")


check_layout()


def warm() -> None:
    """Compile (or load from the cache) every kernel with the argument types used at run time."""
    from .. import plant as plant_ref
    p = plant_ref.PlantParameters()
    x = plant_ref.equilibrium(p, 1e-4)
    v = np.full(4, 1.0)
    args = (p.ddv, p.cylinders[0], p.cylinders[1], p.ram, np.asarray(p.supply_pressure, dtype=float),
            np.asarray(p.return_pressure, dtype=float))
    plant.integrate(x, v, 1e-3, 2, True, *args)
    from ..scenario import from_mapping
    from ..simulator import Simulator
    sim = Simulator(from_mapping({"duration": 0.01, "faults": [{"kind": "sensor_hard", "lane": 1, "magnitude": 0.0,
                                                                "onset": 0.0}]}))
    for _ in range(3):
        sim.step()
    ranges.warm()
    u = np.array([1.0, 1.0, 1.0, 1.0, 2e7])
    ddv.derivatives(x[:7], u, p.ddv)
    ddv.jacobian_state(x[:7], u, p.ddv)
    ddv.jacobian_params(x[:7], u, p.ddv)
    ddv.outputs(x[:7], p.ddv)
    ddv.output_jacobian_state(x[:7], p.ddv)
    ddv.output_jacobian_params(x[:7], p.ddv)
    uc = np.array([1e-4, 0.0, 0.0, 2.0e7, 5e5])
    cylinder.derivatives(x[7:9].copy(), uc, p.cylinders[0])
    cylinder.jacobians(x[7:9].copy(), uc, p.cylinders[0])
