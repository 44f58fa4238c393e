"""The ``/fdi/decisions`` message, written and read in one place.

fusion_node publishes a ``diagnostic_msgs/DiagnosticArray`` with one ``DiagnosticStatus`` per
monitored component (:data:`fdi_fusion.catalog.COMPONENTS`): ``hardware_id`` the component,
``level`` OK (no decision), ERROR (fault decided) or STALE (no decision, inputs missing), and for
a decision the values ``fault_class``, ``magnitude`` and ``unit``, ``confidence``, the sample
times (s) ``detected_at``, ``isolated_at``, ``refined_at`` (empty until the class is refined),
``classified_at`` (the current class first named), ``resolved`` (``true``, or ``false`` for a
provisional class: the component located, its class not yet named), ``methods``, ``agreement``
and ``evidence`` (symptoms, space-separated). Any ROS tool shows it (rqt's runtime monitor, ``ros2 topic echo``);
:func:`encode` is what fusion_node writes, :func:`decode` what decision_monitor and the
integration tests' watchers read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticStatus

from actuator_sim.ros import main as ros_main

from .catalog import FAULT_CLASSES
from .fusion import Decision

LEVEL_NAMES = {DiagnosticStatus.OK: "OK", DiagnosticStatus.WARN: "WARN", DiagnosticStatus.ERROR: "ERROR",
               DiagnosticStatus.STALE: "STALE"}


@dataclass(frozen=True)
class ComponentStatus:
    """One component's status as read from ``/fdi/decisions`` (times in s of sample time)."""

    component: str
    level: bytes
    message: str
    fault_class: str | None = None
    magnitude: float = math.nan
    unit: str = ""
    confidence: float = math.nan
    detected_at: float = math.nan
    isolated_at: float = math.nan
    refined_at: float = math.nan
    classified_at: float = math.nan
    resolved: bool = True  # False: a provisional class (catalog.FaultClass.resolved)
    methods: str = ""
    agreement: str = ""
    evidence: tuple[str, ...] = ()

    @property
    def decided(self) -> bool:
        return self.level == DiagnosticStatus.ERROR

    @property
    def level_name(self) -> str:
        return LEVEL_NAMES.get(self.level, str(self.level))


def encode(component: str, d: Decision | None, stale: list[str]) -> DiagnosticStatus:
    """One component's status: OK (no decision), ERROR (fault decided), STALE (inputs missing)."""
    name = f"fdi: {component}"
    if d is None:
        if stale:
            return ros_main.diagnostic_status(name, component, DiagnosticStatus.STALE,
                                              f"inputs stale: {', '.join(stale)}", {"stale": ", ".join(stale)})
        return ros_main.diagnostic_status(name, component, DiagnosticStatus.OK, "no fault", {})
    # a provisional valve decision has no size (NaN)
    message = f"{d.fault_class} ({d.magnitude:.4g} {d.unit})" if math.isfinite(d.magnitude) else d.fault_class
    return ros_main.diagnostic_status(name, component, DiagnosticStatus.ERROR, message, {
        "fault_class": d.fault_class, "magnitude": f"{d.magnitude:.6g}", "unit": d.unit,
        "confidence": f"{d.confidence:.2f}", "detected_at": f"{d.detected_at:.4f}",
        "isolated_at": f"{d.isolated_at:.4f}", "refined_at": "" if math.isnan(d.refined_at) else f"{d.refined_at:.4f}",
        "classified_at": f"{d.classified_at:.4f}",
        "resolved": "true" if FAULT_CLASSES[d.fault_class].resolved else "false",
        "methods": d.methods, "agreement": d.agreement,
        "evidence": " ".join(d.evidence)})


def _number(kv: dict[str, str], key: str) -> float:
    try:
        return float(kv.get(key) or "nan")
    except ValueError:  # another publisher's text: not a number we can use
        return math.nan


def decode(st: DiagnosticStatus) -> ComponentStatus:
    """The component status of one ``DiagnosticStatus`` (missing or unreadable numbers: NaN)."""
    kv = {k.key: k.value for k in st.values}
    return ComponentStatus(
        component=st.hardware_id or st.name, level=st.level, message=st.message,
        fault_class=kv.get("fault_class"), magnitude=_number(kv, "magnitude"), unit=kv.get("unit", ""),
        confidence=_number(kv, "confidence"), detected_at=_number(kv, "detected_at"),
        isolated_at=_number(kv, "isolated_at"), refined_at=_number(kv, "refined_at"),
        classified_at=_number(kv, "classified_at"), resolved=kv.get("resolved", "true") != "false",
        methods=kv.get("methods", ""),
        agreement=kv.get("agreement", ""), evidence=tuple(kv.get("evidence", "").split()))
