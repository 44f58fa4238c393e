"""The /fdi/decisions codec (fdi_fusion.decision_codec): what fusion_node writes is what every
reader gets back; another publisher's unreadable numbers are NaN, not an exception."""

import math

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

from fdi_fusion.decision_codec import decode, encode
from fdi_fusion.fusion import Decision
from fdi_fusion.nodes.decision_monitor import line


def decision(**over) -> Decision:
    d = dict(component="coil2", fault_class="coil_short", magnitude=5.00712, unit="ohm", confidence=1.0,
             detected_at=6.0061, isolated_at=6.0572, methods="ekf+parity", agreement="agree",
             evidence=("E.R2.low", "P.f_R"), refined_at=math.nan, classified_at=6.0572)
    d.update(over)
    return Decision(**d)


def test_a_decision_reads_back_as_written():
    c = decode(encode("coil2", decision(), stale=[]))
    assert c.decided and c.level_name == "ERROR" and c.component == "coil2"
    assert (c.fault_class, c.unit, c.methods, c.agreement) == ("coil_short", "ohm", "ekf+parity", "agree")
    assert c.magnitude == 5.00712 and c.confidence == 1.0
    assert (c.detected_at, c.isolated_at, c.classified_at) == (6.0061, 6.0572, 6.0572)
    assert math.isnan(c.refined_at)  # not refined: written empty, read NaN
    assert c.evidence == ("E.R2.low", "P.f_R")
    assert c.resolved
    assert decode(encode("coil2", decision(refined_at=7.25), stale=[])).refined_at == 7.25
    assert line(c).split() == ["coil2", "ERROR", "coil_short", "5.00712", "ohm", "conf", "1.00", "detected",
                               "6.006", "s", "isolated", "6.057", "s", "ekf+parity", "agree"]


def test_no_decision_is_ok_or_stale_with_the_stale_inputs():
    ok = decode(encode("cylinder1", None, stale=[]))
    assert not ok.decided and ok.level == DiagnosticStatus.OK and ok.message == "no fault"
    stale = decode(encode("cylinder1", None, stale=["ekf.cyl1", "parity"]))
    assert stale.level_name == "STALE" and stale.message == "inputs stale: ekf.cyl1, parity"
    assert math.isnan(stale.magnitude) and stale.fault_class is None
    assert line(stale) == "cylinder1        STALE  inputs stale: ekf.cyl1, parity"


def test_another_publishers_unreadable_numbers_read_as_nan():
    st = DiagnosticStatus(level=DiagnosticStatus.ERROR, name="fdi: coil1", hardware_id="coil1", message="?",
                          values=[KeyValue(key="fault_class", value="coil_break"),
                                  KeyValue(key="magnitude", value="lots"), KeyValue(key="detected_at", value="")])
    c = decode(st)
    assert c.decided and c.fault_class == "coil_break"
    assert math.isnan(c.magnitude) and math.isnan(c.detected_at) and math.isnan(c.isolated_at)
    assert "coil_break" in line(c) and "detected ?" in line(c)


def test_a_provisional_class_reads_back_unresolved_and_without_a_size():
    """The valve located by a spool force, friction or damping not yet told: ``resolved`` false,
    no size (NaN), and the monitor's line says so without a number."""
    c = decode(encode("valve", decision(component="valve", fault_class="valve_unresolved", magnitude=math.nan,
                                        unit="-", evidence=("P.u", "P.yi")), stale=[]))
    assert c.decided and c.fault_class == "valve_unresolved" and not c.resolved
    assert math.isnan(c.magnitude) and c.message == "valve_unresolved"
    assert line(c).split()[:4] == ["valve", "ERROR", "valve_unresolved", "-"]
    # a status without the key (another publisher, an older fusion_node) reads as resolved
    assert decode(DiagnosticStatus(level=DiagnosticStatus.ERROR, hardware_id="valve", message="?",
                                   values=[KeyValue(key="fault_class", value="damping")])).resolved
