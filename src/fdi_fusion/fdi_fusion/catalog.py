"""Monitored components and fault classes (DESIGN section 5), in one place.

Components: ``coil1..4``, ``spool_sensor1..4``, ``current_sensor1..4``, ``valve``,
``cylinder1..2``. Fault classes are named after the paper (chapter 2 and the parity study's
five): the ``actuator_sim`` fault kinds that produce them are listed for the evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass

from actuator_sim.parameters import COILS, HYDRAULIC_SYSTEMS

COMPONENTS: tuple[str, ...] = (
    tuple(f"coil{j}" for j in range(1, COILS + 1))
    + tuple(f"spool_sensor{j}" for j in range(1, COILS + 1))
    + tuple(f"current_sensor{j}" for j in range(1, COILS + 1))
    + ("valve",)
    + tuple(f"cylinder{j}" for j in range(1, HYDRAULIC_SYSTEMS + 1))
)


@dataclass(frozen=True)
class FaultClass:
    name: str
    component: str  # component family: coil, spool_sensor, current_sensor, valve, cylinder
    unit: str  # unit of the magnitude the decision reports
    sim_kinds: tuple[str, ...]  # actuator_sim fault kinds that are this class
    doc: str
    # False: a provisional class, the component located and its class not yet resolved. The
    # coupling does not act on it (no sensor is gated out of the EKF: the filter's estimates are
    # part of the evidence that resolves the class), and it is never the right class of a fault
    resolved: bool = True


FAULT_CLASSES: dict[str, FaultClass] = {c.name: c for c in (
    # a constant LVDT offset is both: the EKF names it a bias (S_b), the parity space an additive
    # sensor fault f_yx; either class is the right diagnosis of either kind
    FaultClass("sensor_bias", "spool_sensor", "V", ("sensor_bias", "spool_sensor"), "spool position sensor bias (S_b)"),
    FaultClass("sensor_scale", "spool_sensor", "1", ("sensor_scale",), "spool sensor scale factor (Skf), relative"),
    FaultClass("sensor_hard", "spool_sensor", "V", ("sensor_hard",), "spool sensor stuck at 0 V or +-10 V"),
    FaultClass("spool_sensor_fault", "spool_sensor", "V", ("spool_sensor", "sensor_bias"),
               "additive spool sensor fault f_yx"),
    FaultClass("spool_sensor_unresolved", "spool_sensor", "V", (),
               "spool sensor fault, class not yet resolved: its LVDT off the median of the other three",
               resolved=False),
    FaultClass("coil_short", "coil", "ohm", ("coil_short",), "shorted turns: R_C down"),
    FaultClass("coil_break", "coil", "ohm", ("coil_break",), "open coil: R_C very high"),
    FaultClass("coil_resistance", "coil", "ohm", ("coil_resistance",), "resistance fault f_R (R_C up)"),
    FaultClass("coil_voltage", "coil", "V", ("coil_voltage",), "additive coil voltage fault f_u"),
    FaultClass("current_sensor_fault", "current_sensor", "A", ("current_sensor",), "coil current sensor fault f_yi"),
    FaultClass("valve_friction", "valve", "N", ("valve_friction",), "increased spool friction (F_C)"),
    FaultClass("damping", "valve", "N*s/m", ("damping",), "mechanical damping fault f_d (D_vis)"),
    # no size: the structured residuals that locate it say a force acts on the spool, not how large
    FaultClass("valve_unresolved", "valve", "-", (),
               "valve (spool) mechanical fault, class not yet resolved: a spool force the U- and "
               "y_i-independent residuals see, with no lane's symptom (friction or damping)",
               resolved=False),
    FaultClass("edge_wear", "cylinder", "m", ("edge_wear",), "valve edge wear of one system's metering edges"),
    FaultClass("inner_leakage", "cylinder", "m^3/(s*Pa)", ("inner_leakage",), "internal cylinder leakage (K_Li)"),
)}


def component_family(component: str) -> str:
    """``coil3`` -> ``coil``, ``valve`` -> ``valve``."""
    return component.rstrip("0123456789")


def lane_of(component: str) -> int:
    """``coil3`` -> 3 (0 for components without a lane)."""
    digits = component[len(component_family(component)):]
    return int(digits) if digits else 0
