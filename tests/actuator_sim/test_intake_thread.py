"""A node's data flow on its own thread (actuator_sim.ros.intake_thread): every message in order, work
handed over from other threads runs on the flow's thread, an error stops the flow and is kept."""

from __future__ import annotations

import os
import threading
import time

import pytest

rclpy = pytest.importorskip("rclpy")

from sensor_msgs.msg import JointState  # noqa: E402

from actuator_sim.bag_io import FrameSerializer  # noqa: E402
from actuator_sim.frame_codec import FrameDecoder  # noqa: E402
from actuator_sim.ros import qos as ros_qos  # noqa: E402
from actuator_sim.ros.intake_thread import IntakeThread  # noqa: E402


@pytest.fixture
def node():
    # a graph of its own: a domain no other test or node uses, localhost only
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=150 + os.getpid() % 50)
    n = rclpy.create_node("intake_thread_test", context=context)
    yield n
    n.destroy_node()
    rclpy.shutdown(context=context)


def _until(cond, timeout: float = 20.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end and not cond():
        time.sleep(0.01)
    return cond()


def _publisher(node, topic: str):
    pub = node.create_publisher(JointState, topic, ros_qos.stream())
    return pub, FrameSerializer(["a", "b"])


def test_every_frame_in_order_on_the_flow_thread_and_calls_between_batches(node):
    pub, serialize = _publisher(node, "/t")
    got, threads, batches = [], set(), []
    decoder = FrameDecoder()

    def take(cdr: bytes) -> None:
        got.append(decoder.decode(cdr)[0])
        threads.add(threading.current_thread().name)

    flow = IntakeThread(node, 0.001, on_batch=lambda: batches.append(len(got)))
    flow.subscribe(JointState, "/t", ros_qos.stream(), take, raw=True)
    flow.start()
    try:
        for k in range(1, 501):
            pub.publish(serialize(k, [float(k), 0.0]))
            if k % 50 == 0:
                time.sleep(0.002)
        assert _until(lambda: len(got) == 500)
        assert got == list(range(1, 501))  # none lost, none reordered
        assert threads == {"intake_thread_test intake"}
        assert 1 < flow.batches <= 500 + 10 * 20  # in batches (plus the waits that time out)
        # a call runs on the flow's thread and returns its result; a posted one runs too
        assert flow.call(lambda: threading.current_thread().name) == "intake_thread_test intake"
        ran = []
        flow.post(lambda: ran.append(threading.current_thread().name))
        assert _until(lambda: ran == ["intake_thread_test intake"])
        with pytest.raises(ZeroDivisionError):  # a call's exception reaches the caller
            flow.call(lambda: 1 / 0)
        assert flow.running and flow.error is None
    finally:
        flow.stop()
    assert not flow.running
    assert flow.call(lambda: 7) == 7  # after the stop: at once, on the caller's thread


def test_an_error_in_a_handler_stops_the_flow_and_is_kept(node):
    pub, serialize = _publisher(node, "/u")

    def take(cdr: bytes) -> None:
        raise IndexError("a handler bug")

    flow = IntakeThread(node, 0.0)
    flow.subscribe(JointState, "/u", ros_qos.stream(), take, raw=True)
    flow.start()
    try:
        assert _until(lambda: pub.get_subscription_count() > 0)
        pub.publish(serialize(1, [1.0, 2.0]))
        assert _until(lambda: not flow.running)
        assert isinstance(flow.error, IndexError) and "a handler bug" in str(flow.error)
    finally:
        flow.stop()


def test_stop_during_a_wait_and_work_handed_over_last_still_runs(node):
    flow = IntakeThread(node, 0.0)
    flow.subscribe(JointState, "/quiet", ros_qos.latched(), lambda m: None)
    flow.start()
    assert _until(lambda: flow.batches > 0)  # waiting on a topic nobody publishes
    ran = []
    flow.post(lambda: ran.append(1))
    flow.stop()
    assert not flow.running and ran == [1]


def test_a_backlog_is_taken_in_rounds_so_a_coupling_frame_is_not_held_behind_it(node, monkeypatch):
    """100 measurements queued and one coupling frame: with 10 per round the frame is taken after
    at most 10 measurements, not after the whole backlog; then the rest, in order."""
    import actuator_sim.ros.intake_thread as it

    queues = {"meas": [f"m{k}" for k in range(100)], "coupling": ["c"]}

    def fake_drain(sub, handler, limit):
        q, n = queues[sub], 0
        while q and n < limit:
            handler(q.pop(0))
            n += 1
        return n

    monkeypatch.setattr(it, "drain", fake_drain)
    flow = IntakeThread(node, 0.0)
    taken = []
    flow._subs = [("meas", taken.append, 10), ("coupling", taken.append, flow.limit)]
    flow._take()
    assert taken.index("c") <= 10
    assert [m for m in taken if m != "c"] == [f"m{k}" for k in range(100)]
    flow.stop()
