"""Process life cycle shared by all nodes of the project: init, spin, clean stop on SIGINT/SIGTERM.

rclpy's own signal handlers shut the context down at once, which would drop messages still
queued in subscriptions. We install ours: a signal sets a flag, the loop stops; a node that
passes ``activity`` (a message counter) keeps taking messages until none arrived for
``quiet_s`` (a recorder must not lose what is still queued), at most ``max_drain_s`` (a source
that still publishes never goes quiet: the recorder then stops 1.5 s after the signal instead of
recording on) and not after a second signal; then ``on_stop`` runs (close bags, print counts)
and the node is destroyed. Exit codes: 0 clean stop, 1 the node reported an
error, 2 bad configuration.
"""

from __future__ import annotations

import faulthandler
import gc
import os
import signal
import sys
import threading
import time
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from . import args as ros_args
from . import exit_watchdog


def make_executor():
    """The classic SingleThreadedExecutor. (rclpy's experimental EventsExecutor has far less
    overhead per callback, but in our tests a recorder on it silently stopped receiving after a
    few seconds; ``FDI_EXECUTOR=events`` still selects it for experiments.) High-rate
    subscribers avoid the per-message executor cost with :func:`drain` instead."""
    if os.environ.get("FDI_EXECUTOR") == "events":
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


def drain(subscription, handler: Callable[[object], None], limit: int = 200) -> int:
    """Take every message already queued in ``subscription`` and pass each to ``handler``.

    One wake-up per batch instead of per message (:class:`actuator_sim.ros.intake_thread.IntakeThread`,
    the probe of the integration tests): at 1 kHz the wake-ups would otherwise cost more than the
    work. At most ``limit`` per call, so that the other subscriptions, timers and services still
    run while a subscriber catches up on a backlog. Returns the number of messages taken.
    """
    n = 0
    while n < limit:
        with subscription.handle:
            info = subscription.handle.take_message(subscription.msg_type, subscription.raw)
        if info is None:
            break
        handler(info[0])
        n += 1
    return n


def run(name: str, factory: Callable[[], object], *, config_errors: tuple[type[BaseException], ...] = (ValueError,),
        done: Callable[[object], bool] = lambda n: False, failed: Callable[[object], bool] = lambda n: False,
        on_stop: Callable[[object], None] = lambda n: None, activity: Callable[[object], int] | None = None,
        quiet_s: float = 0.5, max_drain_s: float = 1.5, argv: list[str] | None = None,
        teardown_s: float = 5.0) -> int:
    # a crash in the middleware (a segmentation fault, an abort) otherwise ends the process with no
    # line in its log: the tracebacks of every thread go to stderr
    faulthandler.enable(all_threads=True)
    args = argv if argv is not None else sys.argv
    files = ros_args.params_files(args)
    for f in files:  # actuator_sim.ros.args: one line and exit code 2, not a traceback
        problem = ros_args.check_params_file(f)
        if problem:
            print(f"{name}: error: {problem}", file=sys.stderr, flush=True)
            return 2
    ros_args.COMMAND_LINE[:] = args  # the values ros_params.declare gives the node, and its unknown names
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as e:  # rcl's argument parser: "Couldn't parse parameter override rule: '-p rate:='"
        first = str(e).split(", at ")[0].removeprefix("failed to initialize rcl: ")
        first = first.replace(". Error: error not set", "")
        print(f"{name}: error: invalid --ros-args: {first}", file=sys.stderr, flush=True)
        return 2
    stop: list[int] = []

    def handler(signum, _frame):
        stop.append(signum)

    # before the node exists: a node may start publishing in its constructor (sim_node's sample
    # thread), and a signal arriving then must still end in a clean stop
    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    _settle_memory()  # what the imports made
    try:
        node = factory()
    except config_errors as e:
        print(f"{name}: error: {e}", file=sys.stderr, flush=True)
        rclpy.try_shutdown()
        return 2
    _settle_memory()  # what the node's construction made (its threads may run: some 15-40 ms, once)
    executor = make_executor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not stop and not done(node):
            executor.spin_once(timeout_sec=0.05)
        if activity is not None and stop:  # drain: take messages until none came for quiet_s
            started = time.monotonic()
            give_up = started + max_drain_s
            first = last = activity(node)
            quiet_since = started
            print(f"{name}: stopping: taking what is still queued (at most {max_drain_s:g} s; "
                  "a second Ctrl-C stops at once)", file=sys.stderr, flush=True)
            while (rclpy.ok() and time.monotonic() - quiet_since < quiet_s and time.monotonic() < give_up
                   and len(stop) < 2):
                executor.spin_once(timeout_sec=0.02)
                now = activity(node)
                if now != last:
                    last, quiet_since = now, time.monotonic()
            why = ("a second signal" if len(stop) >= 2 else "the source still publishing"
                   if time.monotonic() >= give_up else f"{quiet_s:g} s without a message")
            print(f"{name}: took {last - first} more message(s) in {time.monotonic() - started:.2f} s; "
                  f"stopped on {why}", file=sys.stderr, flush=True)
    except ExternalShutdownException:
        pass
    finally:
        try:
            on_stop(node)
        finally:
            rc = 1 if failed(node) else 0
            _teardown_watchdog(name, rc, teardown_s)
            executor.remove_node(node)
            node.destroy_node()
            rclpy.try_shutdown()
            # the node is stopping anyway: a stop signal arriving now (e.g. SIGINT just as a
            # scenario ends) must not turn the exit into a death by signal (code 130) when the
            # interpreter restores the default handlers at exit
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
    return rc


def _settle_memory() -> None:
    """Collect, then exempt every object that exists now from Python's cyclic garbage collector.

    Symptom: in fusion_graph_test, 0-6 of the 13 cases of a run had a coupling frame of their first
    second applied 42-387 ms after its sample, all nodes lagging at once. Cause: the collector's full
    (generation 2) passes walk every tracked object — 100 000-170 000 after importing rclpy,
    numpy, scipy and numba — and took 40-180 ms each, stopping the process, in each node (sim_node
    included) in the first seconds of a run, when the objects made at start-up were promoted.
    After ``gc.freeze()`` a full pass walks only what was made since (measured: no pass over 10 ms
    during a run after it). Safe: frozen objects are never collected, and what the imports and a
    node's construction made lives as long as the process anyway.
    """
    gc.collect()
    gc.freeze()


def _teardown_watchdog(name: str, rc: int, seconds: float) -> None:
    """Exit with ``rc`` if destroying the node (or the interpreter's exit after it) hangs for ``seconds``.

    Fast DDS can deadlock while a node's entities or the participant are destroyed and, at the
    same moment, remote participants leave (the whole graph stopping at once): seen as parity_node
    at 100 % CPU after ``on_stop``, and as an ekf_node that logged its last line and never exited
    (:mod:`actuator_sim.ros.exit_watchdog`: why the watchdog cannot be Python). Everything the node had
    to flush is flushed by then, so exiting is safe. At ``seconds`` faulthandler (no GIL needed)
    writes where every thread is; half a second later the native timers write the reason and exit.
    """
    faulthandler.dump_traceback_later(seconds, exit=False)
    message = f"{name}: middleware teardown did not finish within {seconds:g} s (threads above); exiting with {rc}"
    if exit_watchdog.arm(seconds + 0.5, rc, message):
        return

    def expire() -> None:  # no POSIX timers: a Python thread, and faulthandler's exit as the backstop
        time.sleep(seconds + 0.5)
        print(message, file=sys.stderr, flush=True)
        os._exit(rc)

    threading.Thread(target=expire, daemon=True).start()
    faulthandler.dump_traceback_later(seconds + 3.0, exit=True)


def diagnostic_status(name: str, hardware_id: str, level: bytes, message: str, values: dict):
    """A ``diagnostic_msgs/DiagnosticStatus`` in the ROS convention (``<node>: <task>``), the
    values as strings: the one way every node of the project reports its health."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    return DiagnosticStatus(name=name, hardware_id=hardware_id, level=level, message=message,
                            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])


def publish_diagnostics(node, publisher, statuses) -> None:
    """Publish ``statuses`` as one ``diagnostic_msgs/DiagnosticArray`` stamped with the node's clock."""
    from diagnostic_msgs.msg import DiagnosticArray
    arr = DiagnosticArray(status=list(statuses))
    arr.header.stamp = node.get_clock().now().to_msg()
    publisher.publish(arr)


class SilentInput:
    """A node that has taken no measurement ``after`` s after it started says so, once, with the
    publishers its graph shows on the topic. Seen in the fusion graph test (2026-12-25, a fresh
    clone beside two more busy processes): an ekf_node restarted after a SIGKILL took no sample in
    60 s, and nothing in its log told a DDS match without data (publishers seen) from a discovery
    that never completed (none seen). The check only reads the graph: it changes nothing."""

    def __init__(self, node, topic: str, after: float = 10.0) -> None:
        self.node, self.topic, self.after = node, topic, after
        self.started = time.monotonic()
        self.warned = False

    def check(self, taken: int) -> None:
        """Call on a timer of the node's executor with the frames taken so far (accepted or refused)."""
        if self.warned or taken or time.monotonic() - self.started < self.after:
            return
        self.warned = True
        publishers = self.node.count_publishers(self.topic)
        self.node.get_logger().warning(
            f"no measurement frame in {self.after:g} s since the start; the graph shows {publishers} "
            f"publisher(s) of {self.topic}" + (" (discovered, no data: possibly the Fast DDS bugs a node "
                                              "restarted after a kill meets, README 'A node killed mid-run')"
                                              if publishers else " (none discovered)"))


def stamp_ns(msg) -> int:
    """The header stamp of a stamped message, in integer ns (no float rounding)."""
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def horizon_callback(node, horizon):
    """ekf_node's and parity_node's /fdi/coupling_horizon callback: each frame to ``horizon`` (a
    :class:`~actuator_sim.coupling_horizon.CouplingHorizon`), a bad one refused with its reason."""
    from ..coupling_horizon import HorizonFrame

    def on_horizon(msg) -> None:
        try:
            frame = HorizonFrame.decode(stamp_ns(msg), list(msg.name), list(msg.position))
        except ValueError as e:
            node.get_logger().warning(f"coupling horizon refused: {e}", throttle_duration_sec=1.0)
            return
        if horizon.receive(frame):
            node.get_logger().info(horizon.engaged_message())

    return on_horizon


def frame_message(stamp: int, names, values):
    """A named-channel frame (``sensor_msgs/JointState``) stamped ``stamp`` ns."""
    from sensor_msgs.msg import JointState
    msg = JointState(name=list(names), position=[float(v) for v in values])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamp), 1_000_000_000)
    return msg

