"""The plant integrator (ROS2, fixed step) against scipy's Radau at tight tolerances."""

import numpy as np
from scipy.integrate import solve_ivp

from actuator_sim import plant
from actuator_sim.faults import Fault
from actuator_sim.parameters import SensorSpec
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

NOISELESS = SensorSpec(current_noise=0.0, spool_sensor_noise=0.0, pressure_noise=0.0,
                       ram_position_noise=0.0, ram_velocity_noise=0.0)


def radau(x, voltages, params, dt):
    sol = solve_ivp(lambda t, z: plant.derivatives(z, voltages, params), (0.0, dt), x, method="Radau",
                    rtol=1e-9, atol=np.abs(x) * 1e-10 + 1e-14, jac=lambda t, z: plant.jacobian(z, voltages, params))
    assert sol.success
    return sol.y[:, -1]


class RadauSimulator(Simulator):
    """The simulator's Python path (numpy sensors and electronics) with Radau as the integrator."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, implementation="numpy", **kwargs)

    def advance(self, x, applied, params):
        return radau(x, applied, params, self.dt)


def trajectory(cls, profile, duration=0.5, substeps=2):
    sim = cls(from_mapping({"duration": duration, "seed": 4, "profile": profile, "substeps": substeps}),
              sensors=NOISELESS)
    xs, us = [], []
    for _ in range(sim.scenario.samples):
        m = sim.step()
        us.append(m[:4].copy())
        xs.append(sim.x.copy())
    return np.array(xs), np.array(us), sim


# worst error over the run relative to each state's peak magnitude:
#  [Psi_C1..4, Psi_h, ydot, y, pA1, pB1, pA2, pB2, xdot, x]
CLOSED_LOOP_BOUND = np.array([3e-3] * 5 + [5e-2, 2e-3] + [5e-3] * 4 + [5e-2, 1e-3])


def test_closed_loop_pilot_run_matches_radau_at_the_default_step():
    profile = {"type": "pilot", "amplitude": 0.01}
    ref, _, _ = trajectory(RadauSimulator, profile)
    got, _, _ = trajectory(Simulator, profile)
    rel = np.abs(got - ref).max(axis=0) / np.abs(ref).max(axis=0)
    assert np.all(rel < CLOSED_LOOP_BOUND), dict(zip(plant.STATE_NAMES, rel.round(5)))


def test_fast_sweep_converges_with_substeps():
    """A 2->10 Hz sweep in 0.5 s is the hardest smooth case: 2 substeps give about 1 % on the
    positions and 13 % on the ram velocity peak; 8 substeps cut that by an order of magnitude."""
    profile = {"type": "sweep", "amplitude": 0.0005, "f0": 2.0, "f1": 10.0, "duration": 0.5}
    ref, _, _ = trajectory(RadauSimulator, profile)
    peak = np.abs(ref).max(axis=0)
    coarse = np.abs(trajectory(Simulator, profile, substeps=2)[0] - ref).max(axis=0) / peak
    fine = np.abs(trajectory(Simulator, profile, substeps=8)[0] - ref).max(axis=0) / peak
    assert np.all(fine < coarse / 4), dict(zip(plant.STATE_NAMES, (fine / coarse).round(3)))
    assert np.all(fine < np.array([2e-3] * 5 + [2e-2, 2e-3] + [3e-3] * 4 + [3e-2, 3e-3]))


def test_one_sample_error_through_hard_steps_is_bounded():
    """Steps saturate the coil voltages (+-28 V): with the refined transient samples (and the
    samples that cross the friction knee, checked at their end) each sample's error (restarted
    from the exact state) stays within 0.6 % of the peak for positions and pressures; the spool
    velocity's initial layer after a voltage jump is the worst (15 %)."""
    ref, volts, rsim = trajectory(RadauSimulator, {"type": "step", "amplitude": 3e-3, "period": 0.3}, 0.35)
    sim = Simulator(rsim.scenario)  # the simulator's own integration, from each exact state
    start = np.vstack([plant.equilibrium(sim.base), ref[:-1]])
    err = np.array([sim.advance(start[k], volts[k], sim.params) - ref[k] for k in range(len(ref))])
    rel = np.abs(err).max(axis=0) / np.abs(ref).max(axis=0)
    # measured (benchmarks/integrator_accuracy.py, 2026-12-17): flux 2.2e-4, spool velocity 0.095,
    # spool position 2.9e-3, pressures 3.1e-3, ram 4.5e-3 / 5e-4; without the knee check (before
    # 2026-12-17) flux 2.2e-3, spool position 8.6e-3, pressures 1.4e-2: outside these bounds
    bound = np.array([1e-3] * 5 + [0.15, 6e-3] + [6e-3] * 4 + [9e-3, 1e-3])
    assert np.all(rel < bound), dict(zip(plant.STATE_NAMES, rel.round(5)))


def test_open_coil_is_stiff_but_stable():
    """A coil break (R = 1e6 ohm, eigenvalue about -2e8 1/s) integrates at the normal step."""
    sc = from_mapping({"duration": 0.3, "profile": {"type": "sine", "amplitude": 0.004, "frequency": 5.0}})
    sc.faults = [Fault("coil_break", lane=2, onset=0.1)]
    sim = Simulator(sc)
    for _ in range(sc.samples):
        m = sim.step()
        assert np.all(np.isfinite(m))
    assert abs(m[5]) < 0.01  # i2 of the open coil is noise only
