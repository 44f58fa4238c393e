"""The command line the suite tools share (fdi_evaluate, fdi_false_alarms): the suite, where
its runs go (a local cluster of N workers, this process, a running scheduler), the nodes'
parameter file and the output directory."""

from __future__ import annotations

import argparse
import os


def add_suite_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("suite")
    ap.add_argument("--jobs", type=int, default=None,
                    help="worker processes of the local cluster (default: every core; 1: in this process)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="a running Dask scheduler (tcp://host:8786) instead of a local cluster")
    ap.add_argument("--out", default=None)
    ap.add_argument("--params-file", default=None, metavar="FILE",
                    help="ROS 2 parameter file for ekf_node, parity_node and fusion_node (as given to the nodes)")


def jobs_and_place(jobs: int | None, scheduler: str | None) -> tuple[int, str]:
    """The workers a suite runs on and how the tools name them."""
    n = jobs or os.cpu_count() or 1
    return n, (f"the cluster at {scheduler}" if scheduler else
               "1 worker (this process)" if n == 1 else f"a local cluster of {n} workers")
