#!/usr/bin/env python3
"""Fill numba's cache (NUMBA_CACHE_DIR) with every package's compiled kernels, and the design
cache (FDI_CACHE_DIR) with the nodes' nominal parity design.

Run by setup.sh after each build, so that no node compiles at its first sample (a cold compile
of all kernels takes tens of seconds; a warm start loads them in well under a second). Each
package that has compiled kernels offers ``<package>.kernels.warm()``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time

PACKAGES = ("actuator_sim", "actuator_ekf", "actuator_parity", "fdi_fusion")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--packages", nargs="+", choices=PACKAGES, default=None,
                    help="compile these packages' kernels only (default: every package's, and the parity design)")
    ap.add_argument("--design", action="store_true",
                    help="with --packages: make the nominal parity design too (always without --packages)")
    ap.add_argument("--tree", default="installed tree", help="what to call the imported tree in the log line")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    warmed = []
    for pkg in args.packages or PACKAGES:
        try:
            module = importlib.import_module(f"{pkg}.kernels")
        except ModuleNotFoundError as e:
            if e.name != f"{pkg}.kernels":
                raise  # the kernels module exists but something it imports does not
            continue
        module.warm()
        warmed.append(pkg)
    if args.packages is None or args.design:
        # the nominal parity design of the nodes' configuration (actuator_parity.design_cache): made
        # once per code version, so that no parity_node or fdi_analyze spends 1.5 s on it at its start
        from actuator_parity.design_cache import nominal_design
        from actuator_parity.settings import design_options
        from fdi_fusion.settings import graph_settings

        nominal_design(design_options(graph_settings().parity))
        warmed.append("parity design")
    print(f"[setup] compiled kernels of the {args.tree} ready ({', '.join(warmed)}) in "
          f"{time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
