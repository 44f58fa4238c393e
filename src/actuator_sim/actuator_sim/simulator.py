"""The simulated actuator, one sample at a time: plant + faults + sensors + electronics.

``Simulator.step()`` returns the measurement frame at t_k (channel order
:data:`actuator_sim.channels.MEASUREMENT_CHANNELS`) and advances the plant to t_k+1: sensors are
read at t_k, the electronics computes the coil voltages held over [t_k, t_k+1), the plant is
integrated with ``substeps`` ROS2 steps. ROS-free: the node, the offline ``simulate`` tool and
the tests all drive this class.
"""

from __future__ import annotations

import math

import numpy as np

from . import ddv, kernels, plant
from . import faults as faults_mod
from .channels import MEASUREMENT_CHANNELS, MEASUREMENT_INDEX, ground_truth_parameter_names, system_prefix
from .electronics import Electronics, ElectronicsGains
from .faults import FAULT_KINDS, Fault
from .integrator import ros2_integrate
from .parameters import COILS, DDV, HYDRAULIC_SYSTEMS, SensorSpec
from .profiles import Profile
from .scenario import Scenario
from .sensors import SensorModel

_U = slice(MEASUREMENT_INDEX["U1"], MEASUREMENT_INDEX["U1"] + COILS)
_SPOOL_STROKE = DDV.idx("spool_stroke")
_FRICTION_VELOCITY = DDV.idx("friction_velocity")


class SimulationError(RuntimeError):
    """The plant state became non-finite (a parameter set or fault the model cannot integrate)."""


IMPLEMENTATIONS = ("compiled", "numpy")


_NOTHING_APPLIED = ((), (), 0)  # the key of _update_parameters without faults or drifts


class Simulator:
    """``implementation``: ``compiled`` integrates the plant with :mod:`actuator_sim.kernels`
    (one compiled call per sample), ``numpy`` with the reference functions of :mod:`plant`."""

    def __init__(self, scenario: Scenario, sensors: SensorSpec | None = None,
                 gains: ElectronicsGains | None = None, implementation: str = "compiled") -> None:
        if implementation not in IMPLEMENTATIONS:
            raise ValueError(f"implementation: one of {', '.join(IMPLEMENTATIONS)}, got {implementation!r}")
        self.implementation = implementation
        self._plant_arrays: tuple | None = None
        self.scenario = scenario
        self.dt = 1.0 / scenario.rate
        self.h = self.dt / scenario.substeps
        self.k = 0
        self.base = scenario.parameters.copy()
        self.base.validate()
        self.faults: list[Fault] = list(scenario.faults)
        self.runtime_faults: dict[tuple[str, int], Fault] = {}
        self.drifts = list(scenario.drifts)
        rng = np.random.default_rng(scenario.seed)
        self.sensors = SensorModel(sensors or SensorSpec(), rng)
        self.electronics = Electronics(gains or ElectronicsGains(), self.dt)
        self.profile = Profile(scenario.profile, scenario.seed, self.dt)
        self.x = plant.equilibrium(self.base)
        self.measurement = np.zeros(len(MEASUREMENT_CHANNELS))
        self._key: tuple | None = None
        self.params = self.base
        self.signals = faults_mod.SignalFaults()
        self.active: dict[str, float] = {}
        self._applied_prev = np.zeros(COILS)
        # (the transient settings are read at construction by the compiled path)
        self.transient_voltage_jump = ddv.FAST_VOLTAGE_JUMP  # V
        self.transient_refinement = ddv.TRANSIENT_REFINEMENT
        self.transient_spool_speed = ddv.FAST_SPOOL_SPEED  # m/s
        if implementation == "compiled":  # the arrays of kernels.sample.step
            self._k_gains = self.electronics.kernel_gains()
            self._k_state = np.zeros(3)  # electronics: last spool measurement, has one, spool command
            spec = self.sensors.spec
            self._k_limits = (float(spec.spool_sensor_limit), float(spec.pressure_range[0]),
                              float(spec.pressure_range[1]))
            self._k_transients = np.array([self.transient_voltage_jump, self.transient_spool_speed,
                                           float(self.transient_refinement), ddv.KNEE_CROSSING])

    @property
    def t(self) -> float:
        """Time of the next sample (s)."""
        return self.k * self.dt

    # -- faults at run time -----------------------------------------------------------------
    def set_runtime_fault(self, kind: str, lane: int, magnitude: float, ramp: float = 0.0) -> None:
        """Start (or change, or with the neutral magnitude clear) a fault from now on."""
        k = FAULT_KINDS[kind]
        neutral = (kind == "sensor_hard" and np.isnan(magnitude)) or magnitude == k.neutral
        if neutral:
            self.runtime_faults.pop((kind, lane), None)
            return
        self.runtime_faults[(kind, lane)] = Fault(kind=kind, lane=lane, magnitude=float(magnitude),
                                                  onset=self.t, ramp=ramp if k.ramp_allowed else 0.0)

    def all_faults(self) -> list[Fault]:
        return self.faults + list(self.runtime_faults.values())

    def _update_parameters(self, t: float) -> None:
        if self._key == _NOTHING_APPLIED and not self.faults and not self.runtime_faults and not self.drifts:
            return  # healthy, no drift, and so already at the base parameters (saves 7 us a sample)
        fl = self.all_faults()
        key = (tuple(f.value(t) for f in fl), tuple(d.temperature_rise(t) for d in self.drifts), len(fl))
        if key != self._key:
            self.params, self.signals, self.active = faults_mod.apply(self.base, fl, self.drifts, t)
            self._key = key

    # -- one sample -------------------------------------------------------------------------
    def step(self, demand: float | None = None) -> np.ndarray:
        """Measurement frame at t_k; advances the plant to t_k+1. Returns an internal buffer."""
        t = self.t
        self._update_parameters(t)
        if demand is not None:
            self.profile.external = demand
        x_cmd = self.profile.value(t)  # the profile and the sensor noise draw from separate generators
        x = self._sample_compiled(x_cmd) if self.implementation == "compiled" else self._sample_numpy(x_cmd)
        if not math.isfinite(x.sum()):  # NaN or +-inf in any state (one reduction, not two ufunc calls)
            raise SimulationError(f"plant state became non-finite at t = {t + self.dt:.6f} s "
                                  f"(active faults: {self.active or 'none'})")
        self.x = x
        self.k += 1
        return self.measurement

    def _sample_numpy(self, x_cmd: float) -> np.ndarray:
        """Sensors at t_k into the measurement, electronics, plant state at t_k+1 (the reference)."""
        m, sig = self.measurement, self.signals
        self.sensors.measure(self.x, self.params, m, sig.current_offset, sig.spool_offset, sig.stuck)
        m[MEASUREMENT_INDEX["x_cmd"]] = x_cmd
        u = self.electronics.voltages(m, x_cmd)
        m[_U] = u
        return self.advance(self.x, u + sig.coil_voltage, self.params)

    def _sample_compiled(self, x_cmd: float) -> np.ndarray:
        """:meth:`_sample_numpy` as one call of :func:`actuator_sim.kernels.sample.step` (the
        noise row is drawn here, from the same stream)."""
        sig = self.signals
        lvdt_limit, p_low, p_high = self._k_limits
        x = kernels.sample.step(self.x, self.measurement, self.sensors._noise(), x_cmd, sig.current_offset,
                                sig.spool_offset, sig.stuck, sig.coil_voltage, self._applied_prev, self._k_gains,
                                self._k_state, self._k_transients, lvdt_limit, p_low, p_high, self.dt,
                                self.scenario.substeps, *self._arrays(self.params))
        self.electronics.spool_command = float(self._k_state[kernels.sample.SPOOL_COMMAND])
        return x

    def advance(self, x: np.ndarray, applied: np.ndarray, params: plant.PlantParameters) -> np.ndarray:
        """Plant state one sample later with ``applied`` coil voltages held.

        Fast transients are integrated with ``transient_refinement`` times more steps and a
        fresh Jacobian per step: a voltage jump (> ``transient_voltage_jump``) excites the fast
        electrical and spool modes, and a fast-moving spool (> ``transient_spool_speed``) or
        one at its end stops runs through the steep friction knee and the stiff contact. A
        sample that ends fast, at a stop, or with a spool velocity changed by more than
        ``ddv.KNEE_CROSSING`` friction velocities (it crossed the knee) is integrated again so.
        """
        jump = float(np.max(np.abs(applied - self._applied_prev)))
        self._applied_prev = applied
        ymax = params.ddv[_SPOOL_STROKE]
        fast = (jump > self.transient_voltage_jump or abs(x[plant.I_SPOOL]) > ymax
                or abs(x[plant.I_SPOOL - 1]) > self.transient_spool_speed)  # I_SPOOL - 1: spool velocity
        if not fast:
            x1 = self.integrate(x, applied, params, self.dt, self.scenario.substeps)
            speed, knee = abs(x1[plant.I_SPOOL - 1]), ddv.KNEE_CROSSING * params.ddv[_FRICTION_VELOCITY]
            if (speed <= self.transient_spool_speed and abs(x1[plant.I_SPOOL]) <= ymax
                    and abs(x1[plant.I_SPOOL - 1] - x[plant.I_SPOOL - 1]) <= knee):
                return x1
        return self.integrate(x, applied, params, self.dt, self.scenario.substeps * self.transient_refinement,
                              shared_jacobian=False)

    def integrate(self, x: np.ndarray, voltages: np.ndarray, params: plant.PlantParameters,
                  dt: float, substeps: int, shared_jacobian: bool = True) -> np.ndarray:
        """Advance the plant over one sample with the voltages held (``substeps`` ROS2 steps)."""
        if self.implementation == "compiled":
            return kernels.plant.integrate(x, voltages, dt, substeps, shared_jacobian, *self._arrays(params))

        def f(z):
            return plant.derivatives(z, voltages, params)

        def jac(z):
            return plant.jacobian(z, voltages, params)

        return ros2_integrate(x, dt, substeps, f, jac, shared_jacobian)

    def _arrays(self, params: plant.PlantParameters) -> tuple:
        """The parameter set as the kernel's arrays (rebuilt only when a fault changed it)."""
        if self._plant_arrays is None or self._plant_arrays[0] is not params:
            self._plant_arrays = (params, (params.ddv, params.cylinders[0], params.cylinders[1], params.ram,
                                           np.asarray(params.supply_pressure, dtype=float),
                                           np.asarray(params.return_pressure, dtype=float)))
        return self._plant_arrays[1]

    # -- evaluation-only truth --------------------------------------------------------------
    def ground_truth(self) -> tuple[list[str], list[float]]:
        """True parameters, true plant state and active faults (names, values) at the last sample."""
        p = self.params
        values = list(p.ddv) + [v for c in p.cylinders for v in c] + list(p.ram)
        names = list(ground_truth_parameter_names())
        names += [f"state.{n}" for n in plant.STATE_NAMES]
        values += list(self.x)
        names += [f"{system_prefix(j)}.supply_pressure" for j in range(1, HYDRAULIC_SYSTEMS + 1)]
        values += list(p.supply_pressure)
        names.append("electronics.spool_command")
        values.append(self.electronics.spool_command)
        for d_k, d in enumerate(self.drifts):
            names.append(f"drift.coil_temperature.{d_k}")
            values.append(d.temperature_rise(self.t - self.dt))
        for ch, v in sorted(self.active.items()):
            names.append(ch)
            values.append(float(v))
        return names, [float(v) for v in values]
