"""Run the EKF, parity and fusion cores over seeded fault scenarios and print the decisions.

    fusion_report [--scheme adaptive|comparison|none] [--seed 9] [--duration 6] [--fault KIND ...]
    fusion_report --coupling [drift|bias] [--seed 9]   uncoupled against adaptive: coil drift, LVDT bias pull

One scenario per fault kind (onset 2 s, pilot-like profile): for each, every decision with its
component, class, magnitude, confidence, detection and isolation time, methods and evidence.
A decision on a component other than the faulty one is marked WRONG; a fault counts as right when
one decision names its component and class and none is WRONG.
"""

from __future__ import annotations

import argparse
import sys

from ..fusion import SCHEMES, FusionOptions
from ..offline import run_scenario
from ..scoring import TrueFault

PILOT = {"type": "pilot", "amplitude": 0.01}
# the EKF needs seconds of excitation to see a damping or edge wear fault (docs/fusion.md)
SLOW_KINDS = {"damping": 14.0, "edge_wear": 14.0}  # s: their runs last at least this long
CASES = (  # (actuator_sim kind, lane, magnitude)
    ("sensor_bias", 1, 0.5),
    ("spool_sensor", 3, 5e-5),
    ("sensor_scale", 2, 0.1),
    ("coil_short", 2, 0.5),
    ("coil_break", 3, 1.0),
    ("coil_voltage", 1, 2.0),
    ("current_sensor", 2, 0.1),
    ("valve_friction", 0, 3.0),
    ("inner_leakage", 1, 10.0),
    ("sensor_hard", 4, 0.0),
    ("coil_resistance", 4, 0.5),
    ("damping", 0, 3.0),
    ("edge_wear", 2, 2.0e-5),
)


def coupling(seed: int, which: str = "both") -> int:
    """The value of coupling, side by side (issue 5): uncoupled (scheme none) against adaptive."""
    if which in ("both", "drift"):
        coupling_drift(seed)
    if which in ("both", "bias"):
        coupling_bias(seed)
    return 0


def coupling_drift(seed: int) -> None:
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


def coupling_bias(seed: int) -> None:
    truth = {"sensor_bias_2": 0.0, "sensor_bias_3": 0.0, "sensor_bias_4": 0.0, "coulomb_friction": 5.0}
    print("2) LVDT 1 bias +2 V: the healthy lanes' biases and the friction from the fault on (truth 0 V, 5 N): "
          "worst deviation in units of the estimate's own sd, and the share of EKF frames outside 3 sd; the bias "
          "starting while the EKF still converges (0.5 s) and after it converged (2 s)")
    for onset in (0.5, 2.0):
        bias = {"duration": 8.0, "seed": seed, "profile": PILOT,
                "faults": [{"kind": "sensor_bias", "lane": 1, "magnitude": 2.0, "onset": onset}]}
        for scheme in ("none", "adaptive"):
            worst = dict.fromkeys(truth, 0.0)
            outside, frames = [0], [0]

            def watch(t, name, d, onset=onset, worst=worst, outside=outside, frames=frames):
                if name != "ddv" or t < onset:
                    return
                frames[0] += 1
                out = False
                for k, true in truth.items():
                    z = abs(d[k] - true) / max(d[f"{k}.sd"], 1e-12)
                    worst[k] = max(worst[k], z)
                    out |= z > 3.0
                outside[0] += out

            run = run_scenario(bias, FusionOptions(scheme=scheme), on_estimates=watch)
            decided = ", ".join(f"{c} {f}" for _, c, f in run.timeline) or "none"
            print(f"  onset {onset:3.1f} s {scheme:9s} worst |error|/sd: "
                  + ", ".join(f"{k} {v:.1f}" for k, v in worst.items())
                  + f"; frames outside 3 sd {outside[0]} of {frames[0]}; decisions: {decided}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fusion_report", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scheme", choices=SCHEMES, default="adaptive")
    ap.add_argument("--seed", type=int, default=9)
    ap.add_argument("--duration", type=float, default=6.0)
    ap.add_argument("--fault", nargs="*", default=None, help="fault kinds to run (default: all)")
    ap.add_argument("--coupling", nargs="?", const="both", choices=("both", "drift", "bias"),
                    help="run the coupling comparisons instead")
    a = ap.parse_args(argv)
    if a.coupling:
        return coupling(a.seed, a.coupling)
    right = 0
    cases = [c for c in CASES if a.fault is None or c[0] in a.fault]
    for kind, lane, mag in cases:
        fault = TrueFault(kind, lane, 2.0, mag)
        expected, cls = fault.component, set(fault.classes)
        sc = {"duration": max(a.duration, SLOW_KINDS.get(kind, 0.0)), "seed": a.seed, "profile": PILOT,
              "faults": [{"kind": kind, "lane": lane, "magnitude": mag, "onset": 2.0}]}
        run = run_scenario(sc, FusionOptions(scheme=a.scheme))
        print(f"{kind} lane {lane} magnitude {mag:g} (expected {expected}, class {'/'.join(sorted(cls))}):")
        ok, wrong = False, False
        for comp, d in run.decisions.items():
            verdict = "right" if comp == expected and d.fault_class in cls else (
                "component right" if comp == expected else "WRONG")
            ok |= verdict == "right"
            wrong |= verdict == "WRONG"
            history = " -> ".join(f"{c} at {t - 2.0:+.3f} s" for t, k, c in run.timeline if k == comp)
            print(f"  {verdict:15s} {comp:16s} {d.fault_class:20s} {d.magnitude:+.4g} {d.unit:11s} "
                  f"conf {d.confidence:.2f} detected {d.detected_at - 2.0:+.3f} s "
                  f"isolated {d.isolated_at - 2.0:+.3f} s "
                  f"[{d.methods}; {d.agreement}] classes: {history}")
        if not run.timeline:
            print("  no decision")
        right += ok and not wrong
    print(f"{right} of {len(cases)} faults isolated to the right component and class without a wrong decision "
          f"(scheme {a.scheme})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
