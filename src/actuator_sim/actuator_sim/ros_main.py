"""Process life cycle shared by all nodes of the project: init, spin, clean stop on SIGINT/SIGTERM.

rclpy's own signal handlers shut the context down at once, which would drop messages still
queued in subscriptions. We install ours: a signal sets a flag, the loop stops, the node may
drain its queues (``drain_s``), then ``on_stop`` runs (close bags, print counts) and the node
is destroyed. Exit codes: 0 clean stop, 1 the node reported an error, 2 bad configuration.
"""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions


def run(name: str, factory: Callable[[], object], *, config_errors: tuple[type[BaseException], ...] = (ValueError,),
        done: Callable[[object], bool] = lambda n: False, failed: Callable[[object], bool] = lambda n: False,
        on_stop: Callable[[object], None] = lambda n: None, drain_s: float = 0.0,
        argv: list[str] | None = None) -> int:
    rclpy.init(args=argv if argv is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = factory()
    except config_errors as e:
        print(f"{name}: error: {e}", file=sys.stderr, flush=True)
        rclpy.try_shutdown()
        return 2
    stop: list[int] = []

    def handler(signum, _frame):
        stop.append(signum)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not stop and not done(node):
            executor.spin_once(timeout_sec=0.05)
        end = time.monotonic() + drain_s
        while rclpy.ok() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
    except ExternalShutdownException:
        pass
    finally:
        try:
            on_stop(node)
        finally:
            executor.remove_node(node)
            node.destroy_node()
            rclpy.try_shutdown()
    return 1 if failed(node) else 0
