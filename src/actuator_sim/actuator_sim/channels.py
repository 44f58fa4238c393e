"""Channel names of the topic contract: the one place every package takes them from.

Frames travel as ``sensor_msgs/JointState`` used as a named-channel frame: ``name[k]`` is the
channel, ``position[k]`` its value in SI units (V, A, m, m/s, Pa); ``header.stamp`` is the
sample instant. ``U_j`` in the sample stamped t_k is the coil voltage the electronics holds over
[t_k, t_k + T); all sensor channels are read at t_k.
"""

from __future__ import annotations

from .parameters import COILS, CYLINDER, DDV, HYDRAULIC_SYSTEMS, RAM

COIL_VOLTAGES = tuple(f"U{j}" for j in range(1, COILS + 1))  # V, commanded (held over the sample)
COIL_CURRENTS = tuple(f"i{j}" for j in range(1, COILS + 1))  # A, measured
SPOOL_SENSORS = tuple(f"yS{j}" for j in range(1, COILS + 1))  # V, LVDT signals (+-10 V)
CHAMBER_PRESSURES = tuple(f"p{c}{s}" for s in range(1, HYDRAULIC_SYSTEMS + 1) for c in "AB")  # Pa
SUPPLY = tuple(f"p{c}{s}" for s in range(1, HYDRAULIC_SYSTEMS + 1) for c in "SR")  # Pa: pS1 pR1 pS2 pR2
RAM_CHANNELS = ("x_ram", "v_ram")  # m, m/s
DEMAND = ("x_cmd",)  # m, ram position demand

MEASUREMENT_CHANNELS: tuple[str, ...] = (
    COIL_VOLTAGES + COIL_CURRENTS + SPOOL_SENSORS + CHAMBER_PRESSURES + SUPPLY + RAM_CHANNELS + DEMAND
)
MEASUREMENT_INDEX = {n: k for k, n in enumerate(MEASUREMENT_CHANNELS)}


def system_prefix(j: int) -> str:
    """Prefix of hydraulic system j (1-based) in ground-truth names: ``cyl1``, ``cyl2``."""
    return f"cyl{j}"


def ground_truth_parameter_names() -> tuple[str, ...]:
    """Names of the true parameters in /actuator/ground_truth (``ddv.<name>``, ``cylJ.<name>``...)."""
    names = [f"ddv.{n}" for n in DDV.names]
    for j in range(1, HYDRAULIC_SYSTEMS + 1):
        names += [f"{system_prefix(j)}.{n}" for n in CYLINDER.names]
    names += [f"ram.{n}" for n in RAM.names]
    return tuple(names)


def fault_channel(kind: str, lane: int | None) -> str:
    """Ground-truth channel of an active fault: ``fault.<kind>.<lane>`` (lane 0 = not per lane)."""
    return f"fault.{kind}.{lane or 0}"


# Topic names (the contract, README "Topics")
TOPIC_MEASUREMENTS = "/actuator/measurements"
TOPIC_GROUND_TRUTH = "/actuator/ground_truth"
TOPIC_DEMAND = "/actuator/demand"
TOPIC_DIAGNOSTICS = "/diagnostics"
TOPIC_RESIDUALS = "/parity/residuals"  # every sample: alarm flags, fault levels, lane fits
TOPIC_PARITY_STATISTICS = "/parity/statistics"  # every statistics_every-th sample: the whole sample
TOPIC_DECISIONS = "/fdi/decisions"
# the coupling (paper section 5): fusion -> ekf_node and fusion -> parity_node; each frame's stamp
# is the sample time it takes effect at (actuator_sim.stamped_commands)
TOPIC_EKF_GATING = "/fdi/ekf_gating"
TOPIC_PARITY_MODEL = "/fdi/parity_model"
# fusion -> ekf_node and parity_node: how far the fusion has got (actuator_sim.coupling_horizon)
TOPIC_COUPLING_HORIZON = "/fdi/coupling_horizon"


EKF_FILTERS = ("ddv", "cyl1", "cyl2")  # the EKF's filters: the DDV and one cylinder per hydraulic system


def ekf_topic(filter_name: str) -> str:
    """Estimate topic of one EKF filter (``ddv``, ``cyl1``, ``cyl2``)."""
    return f"/ekf/{filter_name}/estimates"


# channels of a /fdi/ekf_gating frame: sensor validity per lane, parameter updates per filter, and
# a restart of the DDV filter on the valid sensors (1.0 in the frame whose gating requires it)
def sensor_valid_channel(channel: str) -> str:
    """``sensor_valid.i2``, ``sensor_valid.yS3``: 1.0 when the EKF may use that sensor."""
    return f"sensor_valid.{channel}"


def parameter_update_channel(filter_name: str) -> str:
    """``parameter_update.cyl1``: 1.0 when that filter's parameters may move (excitation)."""
    return f"parameter_update.{filter_name}"


RESTART_DDV_CHANNEL = "restart.ddv"

# Types of the project's topics (the recorder subscribes to these before a publisher appears)
TOPIC_TYPES = {
    TOPIC_MEASUREMENTS: "sensor_msgs/msg/JointState",
    TOPIC_GROUND_TRUTH: "sensor_msgs/msg/JointState",
    TOPIC_DEMAND: "std_msgs/msg/Float64",
    TOPIC_DIAGNOSTICS: "diagnostic_msgs/msg/DiagnosticArray",
    ekf_topic("ddv"): "sensor_msgs/msg/JointState",
    ekf_topic("cyl1"): "sensor_msgs/msg/JointState",
    ekf_topic("cyl2"): "sensor_msgs/msg/JointState",
    TOPIC_RESIDUALS: "sensor_msgs/msg/JointState",
    TOPIC_PARITY_STATISTICS: "sensor_msgs/msg/JointState",
    TOPIC_PARITY_MODEL: "sensor_msgs/msg/JointState",
    TOPIC_EKF_GATING: "sensor_msgs/msg/JointState",
    TOPIC_COUPLING_HORIZON: "sensor_msgs/msg/JointState",
    TOPIC_DECISIONS: "diagnostic_msgs/msg/DiagnosticArray",
    "/clock": "rosgraph_msgs/msg/Clock",
}
# Topics published transient-local: a subscriber that asks for it gets the publisher's history on
# joining (the latched coupling topics; the last seconds of measurements and ground truth, so that
# a recorder loses nothing to the few seconds DDS may take to complete a match). Volatile
# subscribers are compatible and get no history.
TRANSIENT_LOCAL_TOPICS = frozenset({TOPIC_PARITY_MODEL, TOPIC_EKF_GATING, TOPIC_COUPLING_HORIZON, TOPIC_DECISIONS,
                                    TOPIC_RESIDUALS,
                                    TOPIC_PARITY_STATISTICS,
                                    *(ekf_topic(f) for f in EKF_FILTERS),
                                    TOPIC_MEASUREMENTS, TOPIC_GROUND_TRUTH})
