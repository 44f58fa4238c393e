#!/usr/bin/env python3
"""What a parity re-design does to the residual statistics of a healthy run (docs/parity.md,
"Re-design"), on parity_node_test.sh's healthy pilot minute (seed 77).

    python benchmarks/redesign_changeover.py [--seconds 61] [--every 0.3]

Prints, per residual, the worst |mean| / mean limit over the minute:
- without a re-design;
- the hold the change-over replaced (the statistics frozen through 2 windows at the install,
  then continued on the new relations), and a restart of the statistics at the install instead,
  both for a re-design to the same design at every sample: emulated from the run without a
  re-design, since a re-design to the same design changes only the statistics' history;
- the change-over of this code (actuator_parity.generator, redesign_warmup): real re-designs to
  the same design, one every ``--every`` s or so of sample time (ModelInput, no rate limit).
"""

from __future__ import annotations

import argparse

import numpy as np

from actuator_parity import settings
from actuator_parity.model_input import ModelInput
from actuator_parity.offline import simulate_frames
from actuator_sim.channels import MEASUREMENT_CHANNELS

PILOT = {"type": "pilot", "amplitude": 0.01, "bandwidth": 2.0, "mean_interval": 0.6}
HOLD = 10  # samples: 2 windows of 5, the hold the change-over replaced
AFTER = 400  # samples after an install searched for the worst level (4 time constants at 0.99)


def statistics(frames: np.ndarray, every: float | None):
    """Means (NaN before the first window) and limits; with ``every``, re-designs to the same
    design about every ``every`` s (parity node defaults otherwise)."""
    v = {p.name: p.default for p in settings.PARAMS}
    if every is not None:
        v.update(redesign_threshold=0.0, redesign_min_interval=0.0, redesign_delay=0.01)
    s = settings.build(v)
    gen, mi = s.gen, ModelInput(s.gen, s.design_options, s.model_options)
    if every is not None:
        rng, t = np.random.default_rng(1), 1.0
        while t < len(frames) * 1e-3 - 1.0:
            mi.receive(round(t * 1e9), ["ddv.coil_resistance_1"], [float(gen.design.parameters[0])])
            t += every + 0.1 * rng.random()
    means = np.full((len(frames), len(gen.names)), np.nan)
    for k, f in enumerate(frames):
        mi.before_sample(k * 1_000_000)
        smp = gen.process(k * 1_000_000, MEASUREMENT_CHANNELS, f)
        if smp is not None:
            means[k] = smp.mean
    return means, gen


def emulated_worst(means: np.ndarray, lam: np.ndarray, limit: np.ndarray, restart: bool) -> np.ndarray:
    """Worst level over installs at every sample: the statistics held (or restarted at 0) for
    HOLD samples, then updated as before. The recursion is linear, so the difference to the run
    without a re-design decays by the forgetting factor at every sample that updated them."""
    first = int(np.flatnonzero(~np.isnan(means[:, 0]))[0]) + 50
    updated = np.zeros(len(means), bool)
    updated[1:] = np.any(means[1:] != means[:-1], axis=1)
    worst = np.zeros(means.shape[1])
    for s0 in range(first, len(means) - AFTER - HOLD):
        held = np.zeros(means.shape[1]) if restart else means[s0 - 1]
        k = np.arange(s0 + HOLD, s0 + HOLD + AFTER)
        decay = np.cumprod(np.where(updated[k][:, None], lam[None, :], 1.0), axis=0)
        level = np.abs(means[k] + decay * (held - means[s0 + HOLD - 1])[None, :]) / limit
        worst = np.maximum(worst, np.maximum(level.max(axis=0), np.abs(held) / limit))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=61.0)
    ap.add_argument("--every", type=float, default=0.3)
    a = ap.parse_args()
    frames, _ = simulate_frames({"duration": a.seconds, "seed": 77, "profile": PILOT})
    base, gen = statistics(frames, None)
    limit, lam = gen.mean_limit, 1.0 - gen.stats.gain
    first = int(np.flatnonzero(~np.isnan(base[:, 0]))[0]) + 50
    none = np.nanmax(np.abs(base[first:]) / limit, axis=0)
    hold = emulated_worst(base, lam, limit, restart=False)
    restart = emulated_worst(base, lam, limit, restart=True)
    changed, gen2 = statistics(frames, a.every)
    over = np.nanmax(np.abs(changed[first:]) / limit, axis=0)
    print(f"worst |mean| / limit over {a.seconds:g} s of healthy pilot (seed 77); "
          f"change-over: {gen2.counters.redesigns} re-designs")
    print(f"{'residual':32s} {'none':>6s} {'hold':>6s} {'restart':>8s} {'change-over':>12s}")
    for n, *row in zip(gen.names, none, hold, restart, over):
        print(f"{n:32s} {row[0]:6.2f} {row[1]:6.2f} {row[2]:8.2f} {row[3]:12.2f}")


if __name__ == "__main__":
    main()
