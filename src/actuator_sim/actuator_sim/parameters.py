"""Typed, documented physical parameter sets of the actuator (DESIGN section 5).

Every model function of :mod:`actuator_sim.ddv` and :mod:`actuator_sim.cylinder` takes its
parameters as a plain numpy vector, so that the EKF can put estimated values (paper eq. 4-5) into
the same functions. This module is the single place where the order, units, reference values and
admissible ranges of those vectors are defined.

The numbers are a plausible, self-consistent reference set, not sourced data; the consistency
checks are in :func:`reference_checks` and in ``docs/physics.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

COILS = 4
HYDRAULIC_SYSTEMS = 2


@dataclass(frozen=True)
class ParameterSpec:
    """One physical parameter: name (paper vocabulary), unit, reference value, admissible range."""

    name: str
    symbol: str
    unit: str
    default: float
    low: float
    high: float
    doc: str


class ParameterSet:
    """An ordered set of :class:`ParameterSpec` with vector <-> name conversion and validation."""

    def __init__(self, title: str, specs: tuple[ParameterSpec, ...]) -> None:
        self.title = title
        self.specs = specs
        self.names: tuple[str, ...] = tuple(s.name for s in specs)
        self.index: dict[str, int] = {n: k for k, n in enumerate(self.names)}
        if len(self.index) != len(self.names):
            raise ValueError(f"duplicate parameter names in {title}")
        self.size = len(specs)
        self.low = np.array([s.low for s in specs])
        self.high = np.array([s.high for s in specs])

    def default(self) -> np.ndarray:
        """Reference parameter vector (a fresh copy)."""
        return np.array([s.default for s in self.specs], dtype=float)

    def idx(self, name: str) -> int:
        try:
            return self.index[name]
        except KeyError:
            raise KeyError(f"{self.title} has no parameter {name!r}; known: {', '.join(self.names)}") from None

    def vector(self, **values: float) -> np.ndarray:
        """Reference vector with some entries replaced by name, validated."""
        p = self.default()
        for name, value in values.items():
            p[self.idx(name)] = float(value)
        self.validate(p)
        return p

    def validate(self, p: np.ndarray) -> None:
        """Raise ValueError naming the first parameter that is non-finite or out of its range."""
        p = np.asarray(p, dtype=float)
        if p.shape != (self.size,):
            raise ValueError(f"{self.title}: expected {self.size} parameters, got shape {p.shape}")
        for k, s in enumerate(self.specs):
            v = p[k]
            if not math.isfinite(v):
                raise ValueError(f"{self.title}.{s.name} = {v} is not finite")
            if not (s.low <= v <= s.high):
                raise ValueError(
                    f"{self.title}.{s.name} = {v:g} {s.unit} is outside its admissible range "
                    f"[{s.low:g}, {s.high:g}] {s.unit}"
                )

    def as_dict(self, p: np.ndarray) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, p)}


def _coils(name: str, symbol: str, unit: str, default: float, low: float, high: float, doc: str):
    return tuple(
        ParameterSpec(f"{name}_{j}", f"{symbol}{j}", unit, default, low, high, f"{doc} (coil/lane {j})")
        for j in range(1, COILS + 1)
    )


# --- Direct drive valve with quadruplex force motor (paper eq. 1 and 4) ---------------------------
# The order is fixed: ddv.py unpacks the vector positionally. Sensor parameters (bias, scale
# factor of the four spool position sensors) come last; they enter only the output equation.
DDV = ParameterSet(
    "ddv",
    _coils("coil_resistance", "R_C", "ohm", 10.0, 0.05, 1.0e7,
           "Coil resistance; a break is modelled as an open-circuit resistance")
    + (
        ParameterSpec("leakage_inductance", "L_sigma", "H", 5.0e-3, 1e-4, 1.0, "Coil leakage inductance"),
        ParameterSpec("main_inductance", "L_m", "H", 10.0e-3, 1e-4, 1.0, "Main (magnetising) inductance"),
        ParameterSpec("eddy_time_constant", "tau_e", "s", 0.5e-3, 1e-5, 0.1,
                      "Eddy-current time constant of the main flux"),
        ParameterSpec("force_constant", "K_F", "N/A", 20.0, 0.1, 1e3,
                      "Force-motor constant per coil (= Wb/m: flux per spool displacement)"),
        ParameterSpec("magnetic_stiffness", "k_m", "N/m", 0.0, -1e6, 1e6, "Extra magnetic spring term"),
        ParameterSpec("spool_mass", "m_s", "kg", 0.1, 1e-3, 10.0, "Moving mass of spool and armature"),
        ParameterSpec("spring_stiffness", "c_sp", "N/m", 1.2e5, 1e3, 1e8, "Centring spring stiffness"),
        ParameterSpec("flow_force_gain", "K_ff", "m", 1.7e-3, 0.0, 1.0,
                      "Steady flow-force gain, both systems' metering edges: F = K_ff*(pS-pR)*y"),
        ParameterSpec("viscous_damping", "D_vis", "N*s/m", 20.0, 0.0, 1e5, "Viscous damping of the spool"),
        ParameterSpec("coulomb_friction", "F_C", "N", 5.0, 0.0, 1e3, "Coulomb friction of the spool"),
        ParameterSpec("friction_velocity", "v_F", "m/s", 1.0e-3, 1e-6, 1.0,
                      "Velocity scale of the arctan-smoothed sgn of the friction"),
        ParameterSpec("spool_stroke", "y_max", "m", 1.0e-3, 1e-5, 0.1, "Spool end stops at +-y_max"),
        ParameterSpec("stop_stiffness", "k_stop", "N/m", 1.0e7, 0.0, 1e10, "End-stop contact stiffness"),
        ParameterSpec("stop_damping", "d_stop", "N*s/m", 200.0, 0.0, 1e6, "End-stop contact damping"),
    )
    + _coils("sensor_bias", "S_b", "V", 0.0, -10.0, 10.0, "Spool position sensor bias")
    + _coils("sensor_scale", "Skf_", "V/m", 1.0e4, -1e6, 1e6, "Spool position sensor scale factor")
)

# --- One hydraulic system of the tandem cylinder (paper eq. 2 and 5) ------------------------------
# The first seven entries are the EKF's parameter states of eq. (5), in that order.
CYLINDER = ParameterSet(
    "cylinder",
    (
        ParameterSpec("inner_leakage", "K_Li", "m^3/(s*Pa)", 1.0e-13, 0.0, 1e-9,
                      "Internal (cross-piston) leakage coefficient"),
        ParameterSpec("flow_coefficient", "alpha_D*sqrt(2/rho)", "m^1.5/kg^0.5", 0.61 * math.sqrt(2.0 / 860.0),
                      1e-4, 1.0, "Discharge coefficient times sqrt(2/rho)"),
        ParameterSpec("bulk_modulus", "E", "Pa", 1.0e9, 1e7, 1e11, "Effective bulk modulus of the oil"),
        ParameterSpec("overlap_1", "y01", "m", 2.0e-5, -1e-3, 1e-3, "Overlap of edge P->A"),
        ParameterSpec("overlap_2", "y02", "m", 2.0e-5, -1e-3, 1e-3, "Overlap of edge A->R"),
        ParameterSpec("overlap_3", "y03", "m", 2.0e-5, -1e-3, 1e-3, "Overlap of edge P->B"),
        ParameterSpec("overlap_4", "y04", "m", 2.0e-5, -1e-3, 1e-3, "Overlap of edge B->R"),
        ParameterSpec("piston_area", "A", "m^2", 1.5e-3, 1e-6, 1.0, "Piston area (equal-area ram)"),
        ParameterSpec("dead_volume_a", "V_A0", "m^3", 5.0e-5, 1e-7, 1.0, "Chamber A volume at x = 0"),
        ParameterSpec("dead_volume_b", "V_B0", "m^3", 5.0e-5, 1e-7, 1.0, "Chamber B volume at x = 0"),
        ParameterSpec("port_width", "w", "m", 2.0e-3, 1e-5, 1.0, "Area gradient of the metering edges"),
        ParameterSpec("null_opening", "eps_y", "m", 1.0e-6, 1e-9, 1e-4,
                      "Smoothing of max(0, x_k): laminar null leakage through overlapped edges"),
        ParameterSpec("transition_pressure", "dp_t", "Pa", 1.0e5, 1.0, 1e7,
                      "Pressure below which orifice flow turns laminar (smooths sgn*sqrt)"),
    ),
)

# --- Ram and load (simulation only) ---------------------------------------------------------------
RAM = ParameterSet(
    "ram",
    (
        ParameterSpec("ram_mass", "M", "kg", 1000.0, 1.0, 1e6, "Moving mass of ram and surface (reduced)"),
        ParameterSpec("ram_damping", "d", "N*s/m", 1.0e4, 0.0, 1e8, "Viscous damping of ram and load"),
        ParameterSpec("aero_stiffness", "k_aero", "N/m", 2.0e6, 0.0, 1e9, "Aerodynamic spring load"),
        ParameterSpec("ram_stroke", "x_max", "m", 22.0e-3, 1e-4, 1.0, "Ram end stops at +-x_max"),
        ParameterSpec("ram_stop_stiffness", "k_stop_x", "N/m", 1.0e9, 0.0, 1e12, "Ram end-stop stiffness"),
        ParameterSpec("ram_stop_damping", "d_stop_x", "N*s/m", 1.0e6, 0.0, 1e9, "Ram end-stop damping"),
        ParameterSpec("external_force", "F_ext", "N", 0.0, -1e6, 1e6, "Constant external load force"),
    ),
)

# --- Hydraulic supply, one value per system (constant in the simulation) ---------------------------
SUPPLY_PRESSURE = 206.8e5  # Pa (3000 psi)
RETURN_PRESSURE = 5.0e5  # Pa
COPPER_TEMPERATURE_COEFFICIENT = 0.004  # 1/K, healthy coil-resistance drift


@dataclass(frozen=True)
class SensorSpec:
    """Noise and range of the plant's sensors (standard deviations, SI)."""

    current_noise: float = 1.0e-3  # A
    spool_sensor_noise: float = 5.0e-3  # V
    spool_sensor_limit: float = 10.0  # V, LVDT electronics saturate at +-10 V
    pressure_noise: float = 0.2e5  # Pa
    pressure_range: tuple[float, float] = (0.0, 350.0e5)  # Pa, transducer range
    ram_position_noise: float = 5.0e-6  # m
    ram_velocity_noise: float = 1.0e-4  # m/s


def reference_checks(ddv: np.ndarray | None = None, cyl: np.ndarray | None = None,
                     ram: np.ndarray | None = None) -> dict[str, float]:
    """Derived figures that show a parameter set is consistent (DESIGN section 5 'checks')."""
    d = DDV.as_dict(DDV.default() if ddv is None else ddv)
    c = CYLINDER.as_dict(CYLINDER.default() if cyl is None else cyl)
    r = RAM.as_dict(RAM.default() if ram is None else ram)
    R = d["coil_resistance_1"]
    kf, lm = d["force_constant"], d["main_inductance"]
    dp = SUPPLY_PRESSURE - RETURN_PRESSURE
    magnetic_spring = kf**2 / lm  # the main flux carries K_F*y, the force is (K_F/L_m)*Psi_h
    net_stiffness = d["spring_stiffness"] + d["flow_force_gain"] * dp - magnetic_spring - d["magnetic_stiffness"]
    full_stroke_current = net_stiffness * d["spool_stroke"] / (COILS * kf)
    area = c["piston_area"]
    q_full = c["flow_coefficient"] * c["port_width"] * (d["spool_stroke"] - c["overlap_1"]) * math.sqrt(dp / 2.0)
    hyd_stiffness = HYDRAULIC_SYSTEMS * 2.0 * c["bulk_modulus"] * area**2 / c["dead_volume_a"]
    return {
        "common_mode_time_constant_s": (d["leakage_inductance"] + COILS * lm) / R,
        "magnetic_spring_N_per_m": magnetic_spring,
        "net_spool_stiffness_N_per_m": net_stiffness,
        "full_stroke_current_per_coil_A": full_stroke_current,
        "full_stroke_voltage_per_coil_V": full_stroke_current * R,
        "spool_natural_frequency_Hz": math.sqrt(d["spring_stiffness"] / d["spool_mass"]) / (2 * math.pi),
        "back_emf_damping_N_s_per_m": COILS * kf**2 / R,
        "no_load_ram_rate_m_per_s": q_full / area,
        "stall_force_per_system_N": area * dp,
        "hydraulic_natural_frequency_Hz": math.sqrt((hyd_stiffness + r["aero_stiffness"]) / r["ram_mass"])
        / (2 * math.pi),
        "leakage_at_half_supply_l_per_min": c["inner_leakage"] * dp / 2.0 * 1e3 * 60.0,
    }
