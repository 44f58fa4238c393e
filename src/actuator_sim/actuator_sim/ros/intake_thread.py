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
takes their queued messages (:func:`actuator_sim.ros.main.drain`) in rounds — at most ``per_round``
of each per round, so that while a node catches up on a backlog of measurements the coupling
frames that arrive meanwhile are taken within a few samples of their arrival, not after the
whole backlog — calls the node's ``on_batch``, and starts the next wait no sooner than ``period``
after the last batch began (a bound on the wake-ups, not a delay: data that arrive while a batch
runs are in the next one). The
executor keeps the rest (services, parameters, diagnostics timers) on the main thread. Whatever
those callbacks do with the data flow's state they hand to the thread, which runs it between two
batches: :meth:`IntakeThread.call` (waits for the result: services) or :meth:`IntakeThread.post`
(does not wait: diagnostics timers, parameter changes). The state has one owner and needs no
lock. (A lock shared by the two threads was tried first: CPython's locks are not fair, and on a
busy machine, where a batch takes longer than its period, the thread took the lock back before
the executor could, for a minute: fusion_node's /diagnostics went silent in fusion_graph_test.)

An exception in a handler stops the thread, is logged with its traceback and kept in
:attr:`IntakeThread.error`; the node passes ``done`` and ``failed`` to
:func:`actuator_sim.ros.main.run` so that the process then stops with exit code 1, as with an
exception in an executor callback.
"""

from __future__ import annotations

import queue
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any

import rclpy
from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

from .main import drain

_WAIT_NS = 100_000_000  # a wait returns at least every 0.1 s, so that stop() takes effect


class IntakeThread:
    """The data subscriptions of ``node``, taken on one thread in batches at most every ``period`` s."""

    def __init__(self, node, period: float, on_batch: Callable[[], None] | None = None,
                 limit: int = 5000) -> None:
        self.node = node
        self.period = float(period)
        self.on_batch = on_batch
        self.limit = limit  # messages per subscription and batch: a backlog cannot starve the others
        self.error: BaseException | None = None
        self.batches = 0
        # the subscriptions live on a helper node that no executor spins: only this thread takes them
        self._helper = rclpy.create_node(f"{node.get_name()}_intake", context=node.context)
        self._subs: list[tuple[object, Callable[[object], None], int]] = []
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._calls: queue.SimpleQueue[_Call] = queue.SimpleQueue()
        self._wake = GuardCondition(None, None, context=node.context)  # ends a wait at once: a call, stop()

    def subscribe(self, msg_type, topic: str, qos, handler: Callable[[object], None], raw: bool = False,
                  per_round: int | None = None):
        """Take ``topic`` on this thread: ``handler`` gets each message (``raw``: its CDR bytes), at
        most ``per_round`` per round of a batch (default: all that are queued, up to ``limit``)."""
        if self._thread is not None:
            raise RuntimeError("subscribe before start()")
        sub = self._helper.create_subscription(msg_type, topic, lambda _m: None, qos, raw=raw)
        self._subs.append((sub, handler, per_round or self.limit))
        return sub

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name=f"{self.node.get_name()} intake", daemon=True)
        self._thread.start()

    def post(self, fn: Callable[[], Any]) -> None:
        """``fn()`` run on the data flow's thread between two batches, without waiting for it (its
        exception, if any, stops the data flow as a handler's would)."""
        if not self.running:
            fn()
            return
        self._calls.put(_Call(fn, posted=True))
        self._wake.trigger()

    def call(self, fn: Callable[[], Any], timeout: float = 10.0) -> Any:
        """``fn()`` run on the data flow's thread between two batches; its result (or its exception).
        Called on that thread (or before :meth:`start`, or after the thread ended), it runs at once."""
        if not self.running or threading.current_thread() is self._thread:
            return fn()
        c = _Call(fn)
        self._calls.put(c)
        self._wake.trigger()
        if not c.done.wait(timeout):
            raise TimeoutError(f"the data flow of {self.node.get_name()} did not run a call within {timeout:g} s")
        if c.error is not None:
            raise c.error
        return c.result

    def stop(self, timeout: float = 5.0) -> None:
        """Stop after the batch that runs (if any) and destroy the subscriptions."""
        self._stop.set()
        self._wake.trigger()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)
        if not self.running:  # the thread has ended: whatever was handed over last runs here
            self._run_calls()
        elif self._thread is not threading.current_thread():
            # still in a batch: destroying the subscriptions under it could crash the process
            # (the node is going away, the process ends with it)
            self.node.get_logger().warning(f"data flow still running {timeout:g} s after the stop; left to the exit")
            return
        self._helper.destroy_node()
        self._wake.destroy()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _run_calls(self) -> None:
        while True:
            try:
                c = self._calls.get_nowait()
            except queue.Empty:
                return
            if c.posted:
                c.fn()
                continue
            try:
                c.result = c.fn()
            except Exception as e:  # the caller gets it
                c.error = e
            c.done.set()

    def _take(self) -> None:
        """Rounds over the subscriptions until none has a message (or ``limit`` were taken)."""
        taken, more = 0, True
        while more and taken < self.limit:
            more = False
            for sub, handler, per_round in self._subs:
                n = drain(sub, handler, per_round)
                taken += n
                more = more or n == per_round

    def _run(self) -> None:
        wait_set = _rclpy.WaitSet(len(self._subs), 1, 0, 0, 0, 0, self.node.context.handle)
        try:
            while not self._stop.is_set():
                wait_set.clear_entities()
                for sub, _, _ in self._subs:
                    wait_set.add_subscription(sub.handle)
                wait_set.add_guard_condition(self._wake.handle)
                wait_set.wait(_WAIT_NS)
                started = time.monotonic()
                self._run_calls()
                if self._stop.is_set():
                    break
                self._take()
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


class _Call:
    """One call handed to the data flow's thread, with its outcome."""

    __slots__ = ("done", "error", "fn", "posted", "result")

    def __init__(self, fn: Callable[[], Any], posted: bool = False) -> None:
        self.fn, self.posted, self.result, self.error, self.done = fn, posted, None, None, threading.Event()
