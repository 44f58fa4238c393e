"""A node's data flow on a thread of its own: its subscriptions taken in batches from a small wait set.

Symptom: the high-rate nodes spent most of their CPU waking up, not computing. Cause: every
wake-up of rclpy's executor rebuilds, in Python, the wait set of everything the node has (its
timers, its six parameter services, its own services and subscriptions) — 0.41-0.47 ms of CPU per
wake-up on this machine, so a 3 ms batch timer cost 0.17 core before the first sample was
processed, and shorter batches (less latency) cost more. A wait set of the data subscriptions
alone, waited on by a plain thread, costs some 0.03 ms per wake-up: measured with a 1 kHz
55-channel stream, taking and decoding every frame, 0.10 core with batches of at most 1 ms
against 0.35 (executor timer, 1 ms) and 0.17 (3 ms); ``python benchmarks/intake_benchmark.py``.

So a node hands its data subscriptions (the high-rate stream and the coupling topics that belong
to the same flow) to an :class:`IntakeThread`: the thread waits until one of them has messages,
takes every queued message of each (:func:`actuator_sim.ros_main.drain`), calls the node's
``on_batch``, and starts the next wait no sooner than ``period`` after the last batch began (a
bound on the wake-ups, not a delay: data that arrive while a batch runs are in the next one). The
executor keeps the rest (services, parameters, diagnostics timers) on the main thread. Whatever
the executor's callbacks share with the data flow, they touch under :attr:`IntakeThread.lock`,
which each batch holds while it runs.

An exception in a handler stops the thread, is logged with its traceback and kept in
:attr:`IntakeThread.error`; the node passes ``done`` and ``failed`` to
:func:`actuator_sim.ros_main.run` so that the process then stops with exit code 1, as with an
exception in an executor callback.
"""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable

import rclpy
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

from .ros_main import drain

_WAIT_NS = 100_000_000  # a wait returns at least every 0.1 s, so that stop() takes effect


class IntakeThread:
    """The data subscriptions of ``node``, taken on one thread in batches at most every ``period`` s."""

    def __init__(self, node, period: float, on_batch: Callable[[], None] | None = None,
                 limit: int = 5000) -> None:
        self.node = node
        self.period = float(period)
        self.on_batch = on_batch
        self.limit = limit  # messages per subscription and batch: a backlog cannot starve the others
        self.lock = threading.Lock()
        self.error: BaseException | None = None
        self.batches = 0
        # the subscriptions live on a helper node that no executor spins: only this thread takes them
        self._helper = rclpy.create_node(f"{node.get_name()}_intake", context=node.context)
        self._subs: list[tuple[object, Callable[[object], None]]] = []
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def subscribe(self, msg_type, topic: str, qos, handler: Callable[[object], None], raw: bool = False):
        """Take ``topic`` on this thread: ``handler`` gets each message (``raw``: its CDR bytes)."""
        if self._thread is not None:
            raise RuntimeError("subscribe before start()")
        sub = self._helper.create_subscription(msg_type, topic, lambda _m: None, qos, raw=raw)
        self._subs.append((sub, handler))
        return sub

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name=f"{self.node.get_name()} intake", daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """Stop after the batch that runs (if any) and destroy the subscriptions."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)
        self._helper.destroy_node()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _run(self) -> None:
        wait_set = _rclpy.WaitSet(len(self._subs), 0, 0, 0, 0, 0, self.node.context.handle)
        try:
            while not self._stop.is_set():
                wait_set.clear_entities()
                for sub, _ in self._subs:
                    wait_set.add_subscription(sub.handle)
                wait_set.wait(_WAIT_NS)
                started = time.monotonic()
                with self.lock:
                    if self._stop.is_set():
                        break
                    for sub, handler in self._subs:
                        drain(sub, handler, self.limit)
                    if self.on_batch is not None:
                        self.on_batch()
                    self.batches += 1
                rest = started + self.period - time.monotonic()
                if rest > 0:
                    self._stop.wait(rest)
        except BaseException as e:  # kept: the node stops with exit code 1 (module docstring)
            if self._stop.is_set() or not rclpy.ok(context=self.node.context):
                return  # the context went down under a wait: a normal stop
            self.error = e
            self.node.get_logger().error(f"data flow stopped by an error:\n{traceback.format_exc()}")
