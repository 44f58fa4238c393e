"""ekf_report: the measured figures of the EKF package, regenerated from seeded simulations.

    ekf_report fig2 [--out docs/figures/ekf_fig2_leakage.png]    paper Fig. 2: leakage estimate vs injected
    ekf_report faults                                           plant faults: time to 10 % of the true value
    ekf_report observability                                    local identifiability per operating profile
    ekf_report substeps                                         D_vis against the prediction's ROS2 steps
    ekf_report healthy                                          healthy accuracy of every parameter

Each prints Markdown (the figure command prints where it wrote the PNG); docs/ekf.md holds the
output of the last run with its date.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..estimator import ParameterEKF
from ..models import CYLINDER_ESTIMATED, DDV_ESTIMATED
from ..offline import simulate_and_estimate

PILOT = {"type": "pilot", "amplitude": 0.01}


def fig2(out: str) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sc = {"duration": 20.0, "seed": 3, "profile": PILOT,
          "faults": [{"kind": "inner_leakage", "lane": 1, "magnitude": 10.0, "onset": 5.0}]}
    tr, _ = simulate_and_estimate(sc, ("cyl1",), every=10)
    t, x, sd = tr.arrays("cyl1")
    k = 2  # inner_leakage
    true = tr.true("cyl1.inner_leakage")
    fig, ax = plt.subplots(figsize=(7, 3.6), dpi=120)
    ax.fill_between(t, (x[:, k] - 3 * sd[:, k]) * 1e13, (x[:, k] + 3 * sd[:, k]) * 1e13, alpha=0.25,
                    label="estimate +-3 sigma")
    ax.plot(t, x[:, k] * 1e13, lw=1.2, label="EKF estimate K_Li")
    ax.plot(t, true * 1e13, "k--", lw=1.0, label="injected (truth)")
    ax.axvspan(5.0, t[-1], color="tab:red", alpha=0.06, label="fault active")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("inner leakage K_Li [1e-13 m^3/(s Pa)]")
    ax.set_title("Diagnosis of internal cylinder leakage (x10 on system 1 at t = 5 s)")
    ax.set_ylim(-2, 16)
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    late = t > 10.0
    err = np.abs(x[late, k] / true[late] - 1)
    print(f"wrote {out}; after t = 10 s the estimate is within {100 * err.max():.1f} % of the injected value "
          f"(median {100 * np.median(err):.1f} %)")
    return 0


FAULTS = [
    # (label, fault, filter, state name, truth key)
    ("coil short, coil 2, R -50 %", {"kind": "coil_short", "lane": 2, "magnitude": 0.5}, "ddv",
     "coil_resistance_2", "ddv.coil_resistance_2"),
    ("coil break, coil 3", {"kind": "coil_break", "lane": 3}, "ddv", "coil_resistance_3", None),
    ("valve friction x3", {"kind": "valve_friction", "magnitude": 3.0}, "ddv", "coulomb_friction",
     "ddv.coulomb_friction"),
    ("inner leakage x10, system 1", {"kind": "inner_leakage", "lane": 1, "magnitude": 10.0}, "cyl1",
     "inner_leakage", "cyl1.inner_leakage"),
    ("valve edge wear 10 um, system 1", {"kind": "edge_wear", "lane": 1, "magnitude": 1e-5}, "cyl1",
     "overlap_1", "cyl1.overlap_1"),
    ("LVDT 1 bias +0.5 V", {"kind": "sensor_bias", "lane": 1, "magnitude": 0.5}, "ddv", "sensor_bias_1",
     "ddv.sensor_bias_1"),
    ("LVDT 2 scale +5 %", {"kind": "sensor_scale", "lane": 2, "magnitude": 0.05}, "ddv", "sensor_scale_2",
     "ddv.sensor_scale_2"),
]


def faults() -> int:
    onset, dur = 2.0, 10.0
    print("| fault (onset 2 s, pilot profile, seed 3) | parameter | true value | estimate at end (+-1 sd) | "
          "time to stay within 10 % |")
    print("|---|---|---|---|---|")
    for label, fault, filt, state, key in FAULTS:
        sc = {"duration": dur, "seed": 3, "profile": PILOT, "faults": [dict(fault, onset=onset)]}
        tr, bank = simulate_and_estimate(sc, (filt,), every=10)
        t, x, sd = tr.arrays(filt)
        k = bank.filters[filt].model.state_names.index(state)
        if key is None:  # break: the estimate must leave the healthy range (> 10x nominal)
            ok = x[:, k] > 100.0
            true_s = "open circuit (1e6 ohm)"
        else:
            true = tr.true(key)
            ok = np.abs(x[:, k] - true) <= 0.1 * np.abs(true)
            true_s = f"{true[-1]:.4g}"
        after = t >= onset
        delay = next((t[i] - onset for i in np.nonzero(after)[0] if ok[i:].all()), None)
        d = "not reached" if delay is None else f"{delay:.2f} s"
        print(f"| {label} | {state} | {true_s} | {x[-1, k]:.4g} +- {sd[-1, k]:.2g} | {d} |")
    return 0


def _gramian(filter_name: str, profile: dict, seconds: float = 2.0) -> tuple[np.ndarray, list[str]]:
    """Observability Gramian of the augmented (parameter-extended) linearized discrete model along a
    simulated trajectory: G = sum_k Psi_k' H_k' R^-1 H_k Psi_k with Psi_k = Phi_k-1 ... Phi_0,
    parameters constant (no eq. 9 decay), in the filter's scaled coordinates."""
    sc = {"duration": seconds + 1.0, "seed": 5, "profile": profile}
    tr, bank = simulate_and_estimate(sc, (filter_name,), every=1)
    f: ParameterEKF = bank.filters[filter_name]
    model, s, nd, n = f.model, f.scale, f.nd, f.n
    t, xs, _ = tr.arrays(filter_name)
    start = np.searchsorted(t, 1.0)  # after the filter settled
    Rinv = np.diag(1.0 / (f.tuning.measurement_sd ** 2))
    G = np.zeros((n, n))
    Psi = np.eye(n)
    dt = 1e-3
    u_of = _inputs(filter_name, sc)
    for k in range(start, len(t) - 1):
        x = xs[k]
        H = model.output_jacobian(x) * s
        G += Psi.T @ H.T @ Rinv @ H @ Psi
        J = model.jacobian(x, u_of[k]) * s / s[:nd, None]
        F = np.zeros((n, n))
        F[:nd] = J
        Psi = np.linalg.solve(np.eye(n) - dt * F, Psi)
    return G, list(model.state_names)


def _inputs(filter_name: str, scenario: dict) -> list[np.ndarray]:
    from actuator_sim.channels import MEASUREMENT_CHANNELS
    from actuator_sim.scenario import from_mapping
    from actuator_sim.simulator import Simulator

    from ..frames import FrameMap

    sc = from_mapping(scenario)
    sim = Simulator(sc)
    fm = FrameMap(MEASUREMENT_CHANNELS)
    out = []
    for _ in range(sc.samples):
        m = sim.step()
        if filter_name == "ddv":
            out.append(fm.ddv(m)[1])
        else:
            out.append(fm.cylinder(m, int(filter_name[-1]), fm.spool_position(m))[1])
    return out


PROFILES = {
    "pilot": PILOT,
    "steps 4 mm": {"type": "step", "amplitude": 0.004, "period": 1.0},
    "sweep 0.5-8 Hz": {"type": "sweep", "amplitude": 0.002, "f0": 0.5, "f1": 8.0},
    "quiet hold": {"type": "hold", "value": 0.0},
}


def observability() -> int:
    for filt, names in (("ddv", DDV_ESTIMATED), ("cyl1", CYLINDER_ESTIMATED)):
        print(f"\n### {filt} filter: Cramer-Rao bound of each parameter over 2 s, relative to its scale\n")
        print("Local observability Gramian of the parameter-extended linearized model along the simulated "
              "trajectory (after 1 s of settling); rank with relative tolerance 1e-10; "
              "CRB = sqrt(diag((G + 1e-8 I)^-1)) "
              "in the filter's scaled units (1 = the parameter's typical magnitude). A parameter is taken as "
              "identifiable when its CRB is below 0.1.\n")
        header = "| parameter | " + " | ".join(PROFILES) + " |"
        print(header)
        print("|---" * (len(PROFILES) + 1) + "|")
        crbs, ranks = {}, {}
        for pname, prof in PROFILES.items():
            G, states = _gramian(filt, prof)
            ev = np.linalg.eigvalsh(G)
            ranks[pname] = int(np.sum(ev > ev.max() * 1e-10))
            # a weak prior (sd 1e4 scale units) keeps G invertible; an unidentifiable direction then
            # shows as a CRB near 1e4 instead of being projected away as a pseudo-inverse would do
            crb = np.sqrt(np.diag(np.linalg.inv(G + 1e-8 * np.eye(len(G)))))
            crbs[pname] = dict(zip(states, crb))
        for name in names:
            cells = []
            for pname in PROFILES:
                v = crbs[pname][name]
                cells.append(f"{v:.1e}{'' if v < 0.1 else ' (not identifiable)'}")
            print(f"| {name} | " + " | ".join(cells) + " |")
        print(f"| rank of G (of {len(states)}) | " + " | ".join(str(ranks[p]) for p in PROFILES) + " |")
    return 0


def healthy() -> int:
    """Worst error of every estimate from 2 s to 4 s of a healthy pilot run (seed 3, the tests' run)."""
    tr, bank = simulate_and_estimate({"duration": 4.0, "seed": 3, "profile": PILOT}, ("ddv", "cyl1"), every=50)
    print("| filter | parameter | truth | worst error from 2 s to 4 s | worst error / truth |")
    print("|---|---|---|---|---|")
    for filt, prefix in (("ddv", "ddv"), ("cyl1", "cyl1")):
        t, x, _ = tr.arrays(filt)
        f = bank.filters[filt]
        late = t >= 2.0
        for k, name in enumerate(f.model.state_names[f.nd:], start=f.nd):
            true = tr.true(f"{prefix}.{name}")[late]
            err = np.abs(x[late, k] - true).max()
            rel = err / abs(true[0]) if true[0] else float("nan")
            print(f"| {filt} | {name} | {true[0]:.4g} | {err:.3g} | {100 * rel:.2f} % |")
    return 0


def substeps() -> int:
    """How the discretization of the state prediction shows in the damping estimate."""
    from actuator_sim.channels import MEASUREMENT_CHANNELS
    from actuator_sim.scenario import from_mapping
    from actuator_sim.simulator import Simulator

    from ..frames import FrameMap
    from ..models import DdvFilterModel
    from ..tuning import ddv_tuning

    sc = from_mapping({"duration": 6.0, "seed": 3, "profile": PILOT})
    sim = Simulator(sc)
    fm = FrameMap(MEASUREMENT_CHANNELS)
    data = [fm.ddv(sim.step()) for _ in range(sc.samples)]
    k = DdvFilterModel().state_names.index("viscous_damping")
    print("| ROS2 steps per sample in the DDV prediction | D_vis at 6 s (+-1 sd), truth 20 N s/m |")
    print("|---|---|")
    for n in (1, 2, 4):
        t = ddv_tuning()
        t.state_substeps = n
        f = ParameterEKF(DdvFilterModel(), t, 1e-3)
        for i, (z, u) in enumerate(data):
            f.step(i * 1_000_000, z, u)
        print(f"| {n} | {f.x[k]:.1f} +- {f.sd[k]:.1f} |")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="ekf_report", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    f = sub.add_parser("fig2")
    f.add_argument("--out", default="docs/figures/ekf_fig2_leakage.png")
    sub.add_parser("faults")
    sub.add_parser("observability")
    sub.add_parser("substeps")
    sub.add_parser("healthy")
    a = ap.parse_args(argv)
    if a.cmd == "fig2":
        return fig2(a.out)
    if a.cmd == "faults":
        return faults()
    if a.cmd == "substeps":
        return substeps()
    if a.cmd == "healthy":
        return healthy()
    return observability()


if __name__ == "__main__":
    sys.exit(main())
