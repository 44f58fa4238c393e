"""The distributed engine of the offline tools: independent tasks (a bag of a fleet, a run of an
evaluation suite) on Dask distributed.

``fdi_analyze`` and ``fdi_evaluate`` hand their tasks to :class:`Engine`: by default a
``LocalCluster`` on this machine, one worker process per core, one task at a time per worker
(each task is one Python loop over samples: threads would only contend for the interpreter);
``scheduler="tcp://host:8786"`` uses a running cluster instead (``dask scheduler`` on one
machine, ``dask worker tcp://host:8786`` on each, every one with the workspace installed and
sourced). Resilience is the engine's: a worker that dies (killed, out of memory) has its
tasks run again on another worker — the scheduler allows a task three lost workers
(``distributed.scheduler.allowed-failures``) before it reports the task as failed — and a
``LocalCluster``'s nanny starts a new worker in its place. Every task's result is collected
once, in the order the tasks were given.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence
from typing import Any

# the engine's own log lines below WARNING (worker start-up, task stealing) are not the user's business
ENGINE_LOG_LEVEL = logging.ERROR


class EngineError(RuntimeError):
    """The engine could not start or reach its scheduler (the reason in the message)."""


def default_workers() -> int:
    return os.cpu_count() or 1


class Engine:
    """``with Engine(scheduler, workers) as engine: results = engine.map(fn, items, labels)``."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None, connect_timeout: float = 10.0) -> None:
        from distributed import Client, LocalCluster
        self.cluster = None
        if workers is not None and workers < 1:
            raise EngineError(f"workers must be >= 1, got {workers}")
        try:
            if scheduler:
                self.client = Client(scheduler, timeout=connect_timeout)
            else:
                self.cluster = LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1,
                                            processes=True, dashboard_address=None,
                                            silence_logs=ENGINE_LOG_LEVEL)
                self.client = Client(self.cluster)
        except (OSError, TimeoutError) as e:
            if self.cluster is not None:
                self.cluster.close()
            where = f"the scheduler {scheduler}" if scheduler else "a local cluster"
            raise EngineError(f"cannot reach {where} ({type(e).__name__}: {e})") from None
        self.address = scheduler or "local"

    @property
    def workers(self) -> int:
        """Workers connected now."""
        return len(self.client.scheduler_info()["workers"])

    def worker_pids(self) -> dict[str, int]:
        """Worker address -> process id (of the worker process, not its nanny)."""
        return self.client.run(os.getpid)

    def map(self, fn: Callable[..., Any], items: Sequence[Any], labels: Sequence[str],
            on_done: Callable[[int, Any], None] | None = None, **kwargs: Any) -> list[Any]:
        """``fn(item, **kwargs)`` for every item as one task each; the results in ``items``'
        order. ``on_done(index, result)`` as each task finishes (for a progress bar). A task
        that raises re-raises here (the tools' tasks return their errors instead)."""
        from distributed import as_completed
        if len(labels) != len(items):
            raise ValueError(f"{len(labels)} labels for {len(items)} items")
        keys = [f"{getattr(fn, '__name__', 'task')}-{k}-{label}" for k, label in enumerate(labels)]
        futures = self.client.map(fn, list(items), key=keys, pure=False, **kwargs)
        index = {f.key: k for k, f in enumerate(futures)}
        results: list[Any] = [None] * len(items)
        for fut in as_completed(futures):
            k = index[fut.key]
            results[k] = fut.result()
            if on_done is not None:
                on_done(k, results[k])
        return results

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def __enter__(self) -> Engine:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
