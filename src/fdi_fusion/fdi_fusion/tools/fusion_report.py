"""Run the EKF, parity and fusion cores over seeded fault scenarios and print the decisions.

    fusion_report [--scheme adaptive|comparison|none] [--seed 9] [--duration 6] [--fault KIND ...]
    fusion_report --coupling [--seed 9]     uncoupled against adaptive: coil drift, LVDT bias pull

One scenario per fault kind (onset 2 s, pilot-like profile): for each, every decision with its
component, class, magnitude, confidence, detection and isolation time, methods and evidence.
A decision on a component other than the faulty one is marked WRONG; a fault counts as right when
one decision names its component and class and none is WRONG.
"""

from __future__ import annotations

import argparse
import sys

from ..catalog import FAULT_CLASSES
from ..fusion import SCHEMES, FusionOptions
from ..offline import run_scenario

PILOT = {"type": "pilot", "amplitude": 0.01}
CASES = (  # (actuator_sim kind, lane, magnitude, expected component)
    ("sensor_bias", 1, 0.5, "spool_sensor1"),
    ("spool_sensor", 3, 5e-5, "spool_sensor3"),
    ("sensor_scale", 2, 0.1, "spool_sensor2"),
    ("coil_short", 2, 0.5, "coil2"),
    ("coil_break", 3, 1.0, "coil3"),
    ("coil_voltage", 1, 2.0, "coil1"),
    ("current_sensor", 2, 0.1, "current_sensor2"),
    ("valve_friction", 0, 3.0, "valve"),
    ("inner_leakage", 1, 10.0, "cylinder1"),
)


def coupling(seed: int) -> int:
    """The value of coupling, side by side (issue 5): uncoupled (scheme none) against adaptive."""
    drift = {"duration": 80.0, "seed": seed, "profile": PILOT,
             "drifts": [{"kind": "coil_temperature", "delta_kelvin": 40, "onset": 5.0, "duration": 60.0}],
             "faults": [{"kind": "coil_short", "lane": 3, "magnitude": 0.5, "onset": 70.0}]}
    print("1) healthy coil heating +40 K over 60 s (5-65 s, about +16 % R on every coil), then coil 3 short "
          "-50 % at 70 s")
    for scheme in ("none", "adaptive"):
        run = run_scenario(drift, FusionOptions(scheme=scheme), count_window=(5.0, 70.0))
        before = [(t, c, f) for t, c, f in run.timeline if t < 70.0]
        after = [(t, c, f) for t, c, f in run.timeline if t >= 70.0]
        print(f"  {scheme:9s} parity re-designs {run.redesigns:2d}; samples with a parity alarm during the drift "
              f"{run.parity_alarm_samples} of 65000; decisions during the drift: "
              f"{', '.join(f'{c} {f} at {t:.2f} s' for t, c, f in before) or 'none'}; after the short: "
              f"{', '.join(f'{c} {f} at +{t - 70.0:.3f} s' for t, c, f in after) or 'none'}")
    bias = {"duration": 8.0, "seed": seed, "profile": PILOT,
            "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 2.0, "onset": 2.0}]}
    print("2) LVDT 1 bias +2 V at 2 s: EKF estimates at 8 s (truth: S_b2..4 = 0 V, F_C = 5 N)")
    for scheme in ("none", "adaptive"):
        run = run_scenario(bias, FusionOptions(scheme=scheme))
        d = run.estimates.get("ddv", {})
        parts = []
        for name, true in (("sensor_bias_2", 0.0), ("sensor_bias_3", 0.0), ("sensor_bias_4", 0.0),
                           ("coulomb_friction", 5.0)):
            v, sd = d.get(name, float("nan")), d.get(f"{name}.sd", float("nan"))
            parts.append(f"{name} {v:+.3f} (3 sd {3 * sd:.3f}, {'inside' if abs(v - true) <= 3 * sd else 'OUTSIDE'})")
        decided = ", ".join(f"{c} {f}" for _, c, f in run.timeline) or "none"
        print(f"  {scheme:9s} {'; '.join(parts)}; decisions: {decided}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fusion_report", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scheme", choices=SCHEMES, default="adaptive")
    ap.add_argument("--seed", type=int, default=9)
    ap.add_argument("--duration", type=float, default=6.0)
    ap.add_argument("--fault", nargs="*", default=None, help="fault kinds to run (default: all)")
    ap.add_argument("--coupling", action="store_true", help="run the two coupling comparisons instead")
    a = ap.parse_args(argv)
    if a.coupling:
        return coupling(a.seed)
    right = 0
    cases = [c for c in CASES if a.fault is None or c[0] in a.fault]
    for kind, lane, mag, expected in cases:
        sc = {"duration": a.duration, "seed": a.seed, "profile": PILOT,
              "faults": [{"kind": kind, "lane": lane, "magnitude": mag, "onset": 2.0}]}
        run = run_scenario(sc, FusionOptions(scheme=a.scheme))
        cls = {c.name for c in FAULT_CLASSES.values() if kind in c.sim_kinds}
        print(f"{kind} lane {lane} magnitude {mag:g} (expected {expected}, class {'/'.join(sorted(cls))}):")
        ok, wrong = False, False
        for t, comp, _ in run.timeline:
            d = run.decisions[comp]
            verdict = "right" if comp == expected and d.fault_class in cls else (
                "component right" if comp == expected else "WRONG")
            ok |= verdict == "right"
            wrong |= verdict == "WRONG"
            print(f"  {verdict:15s} {comp:16s} {d.fault_class:20s} {d.magnitude:+.4g} {d.unit:11s} "
                  f"conf {d.confidence:.2f} detected {d.detected_at - 2.0:+.3f} s isolated {t - 2.0:+.3f} s "
                  f"[{d.methods}; {d.agreement}]")
        if not run.timeline:
            print("  no decision")
        right += ok and not wrong
    print(f"{right} of {len(cases)} faults isolated to the right component and class without a wrong decision "
          f"(scheme {a.scheme})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
