#!/usr/bin/env python3
"""The DDV filter re-run on what a restarted ekf_node took of the stream, with and without the
pause of the parameter updates after gaps (Tuning.gap_hold).

    python benchmarks/restart_replay.py BAG [--gap-hold 0 0.05] [--every 0.5]

BAG: a recording of the fusion graph test's healthy case (``healthy.bag``, kept in the test's
temporary directory when its known gap fires) with ``/actuator/measurements`` and
``/ekf/ddv/estimates``. The restarted node is where the frames' ``accepted`` count falls back.
Its samples are reconstructed from its frames: all before its first frame (back by its
``accepted``), then in each frame interval as many as ``accepted`` grew, evenly spaced, the
interval's last included. (The node's own picks are not in the bag: the reconstruction has more,
shorter gaps than the node had.) The re-run takes the default DDV tuning (not a parameter file
the node may have had) and no gating frames. Prints, every ``--every`` s of sample time, F_C and
D_vis of the re-run filter at each ``--gap-hold`` beside the live node's, their ranges, and the
gaps and restarts of each. A bag that breaks off is read up to the damage (a warning says so).
docs/ekf.md ("Gaps") quotes it.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np

from actuator_ekf.filters import FilterBank
from actuator_ekf.tuning import ddv_tuning
from actuator_sim.bag_io import BagError, read_frames
from actuator_sim.channels import TOPIC_MEASUREMENTS, ekf_topic
from actuator_sim.mcap_salvage import StorageDamaged

PARAMETERS = ("coulomb_friction", "viscous_damping")


def taken_samples(stamps: np.ndarray, frames: list[tuple[int, float]]) -> list[int]:
    """Indices into ``stamps`` (sorted) of the samples a node took, from its frames' (stamp, accepted)."""
    first_ns, accepted = frames[0]
    i1 = int(np.searchsorted(stamps, first_ns, side="right"))
    taken = list(range(max(0, i1 - int(accepted)), i1))
    for (prev_ns, prev_a), (ns, a) in zip(frames, frames[1:]):
        i0, i1 = (int(np.searchsorted(stamps, s, side="right")) for s in (prev_ns, ns))
        k, available = int(round(a - prev_a)), np.arange(i0, i1)
        if k >= available.size:
            taken += available.tolist()
        elif k > 0:
            taken += available[np.round(np.linspace(0, available.size - 1, k)).astype(int)].tolist()
    return taken


def _read(bag: str, topic: str) -> list:
    """The topic's frames, up to the damage of a bag that breaks off (warned)."""
    frames = []
    try:
        frames.extend(read_frames(bag, topic))
    except StorageDamaged as e:
        print(f"restart_replay: warning: {topic}: read up to the damage ({len(frames)} frames): {e}", file=sys.stderr)
    return frames


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag")
    ap.add_argument("--gap-hold", type=float, nargs="+", default=[0.0, ddv_tuning().gap_hold])
    ap.add_argument("--every", type=float, default=0.5, help="s of sample time between printed rows")
    a = ap.parse_args()
    try:
        meas = [(f.stamp_ns, f.names, f.values) for f in _read(a.bag, TOPIC_MEASUREMENTS)]
        live = [(f.stamp_ns, f.as_dict()) for f in _read(a.bag, ekf_topic("ddv"))]
    except (BagError, OSError) as e:
        print(f"restart_replay: {e}", file=sys.stderr)
        return 2
    if any("accepted" not in d for _, d in live):
        print(f"restart_replay: {ekf_topic('ddv')} frames without an 'accepted' channel", file=sys.stderr)
        return 2
    meas.sort(key=lambda m: m[0])
    falls = [i for i in range(1, len(live)) if live[i][1]["accepted"] < live[i - 1][1]["accepted"]]
    if not falls or not meas:
        print("restart_replay: no restarted ekf_node in this bag (the accepted count never falls back)"
              if meas else "restart_replay: no measurements in this bag", file=sys.stderr)
        return 2
    if len(falls) > 1:
        print(f"restart_replay: warning: {len(falls)} restarts; the first one's node is replayed", file=sys.stderr)
    new = live[falls[0]:falls[1] if len(falls) > 1 else None]
    taken = taken_samples(np.array([m[0] for m in meas]), [(ns, d["accepted"]) for ns, d in new])
    print(f"restarted node: {len(new)} frames from {new[0][0] * 1e-9:.3f} s, {len(taken)} samples reconstructed; "
          f"live counts at the end: gaps {new[-1][1]['gaps']:.0f}, resets {new[-1][1]['resets']:.0f}")
    rows: dict[int, list[str]] = {}
    counts: list[str] = []
    ranges: dict[float, list[tuple[float, float]]] = {}  # (F_C, D_vis) of the printed rows, per hold
    live_at = dict(new)
    for hold in a.gap_hold:
        bank = FilterBank(("ddv",), 1e-3, {"ddv": dataclasses.replace(ddv_tuning(), gap_hold=hold)})
        due = 0
        for j in taken:
            ns, names, values = meas[j]
            bank.process(ns, names, values)
            if ns in live_at and ns >= due:
                # the first frame at or after the period (30 ms: some 1.5 frames of 50 Hz early,
                # so that a frame a few ms before the period's end is not skipped)
                due = ns + int(a.every * 1e9) - 30_000_000
                e = dict(zip(*bank.estimates("ddv")))
                rows.setdefault(ns, []).append(" ".join(f"{e[p]:7.2f}" for p in PARAMETERS))
                ranges.setdefault(hold, []).append(tuple(e[p] for p in PARAMETERS))
        h = bank.filters["ddv"].health
        counts.append(f"gap_hold {hold:g}: gaps {h.gaps}, restarts {h.resets}")
    print(f"{'t [s]':>8}  " + "  ".join(f"gap_hold {h:g}: F_C  D_vis" for h in a.gap_hold) + "  |  live: F_C  D_vis")
    for ns in sorted(rows):
        if len(rows[ns]) == len(a.gap_hold):
            d = live_at[ns]
            print(f"{ns * 1e-9:8.2f}  " + "  ".join(f"{'':>11}{r}" for r in rows[ns])
                  + f"  |  {d[PARAMETERS[0]]:7.2f} {d[PARAMETERS[1]]:7.2f}")
    if not rows:
        print("restart_replay: no frame of the restarted node matched a measurement stamp", file=sys.stderr)
        return 2
    ranges["live"] = [tuple(live_at[ns][p] for p in PARAMETERS) for ns in sorted(rows)]
    for key, v in ranges.items():
        r = np.array(v)
        name = "live" if key == "live" else f"gap_hold {key:g}"
        print(f"{name}: F_C {r[:, 0].min():.2f}..{r[:, 0].max():.2f} N, "
              f"D_vis {r[:, 1].min():.2f}..{r[:, 1].max():.2f} N*s/m over the printed rows")
    print("re-run " + "; ".join(counts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
