#!/usr/bin/env python3
"""Benchmark of the EKF step (actuator_ekf) against a naive baseline, side by side in one run.

    source ros2_ws/env.sh && python benchmarks/ekf_benchmark.py [--repeats 5] [--live-seconds 8]

Compiled: the numba kernel of one sample (actuator_ekf.kernels, the default). Numpy: the same
filter in numpy (the reference the kernel is tested against): analytic Jacobians, eq. 6
implicit-Euler transition with the block inverse, lean update. Baseline: the textbook way with
filterpy — finite-difference Jacobians (central), transition Phi = scipy.linalg.expm(F*T_s),
Euler state prediction, filterpy's update. All run the same 3 s of simulated 1 kHz data;
figures are medians over the repeats (us per filter step). Targets (issue 11): DDV step <= 20 us,
cylinder step <= 10 us (a full step: prediction of state and covariance, measurement update).
Also FilterBank.process per frame (the three filters at ekf_node's cycles, fdi_analyze's offline
path). With --live-seconds, also the CPU of ekf_node on a live 1 kHz stream.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg
from live import node_cpu  # benchmarks/live.py

from actuator_ekf.estimator import ParameterEKF
from actuator_ekf.filters import FILTERS, FilterBank
from actuator_ekf.frames import FrameMap
from actuator_ekf.models import CylinderFilterModel, DdvFilterModel
from actuator_ekf.tuning import PAPER_UPDATE_EVERY, UPDATE_EVERY, cylinder_tuning, ddv_tuning, default_tunings
from actuator_sim.channels import MEASUREMENT_CHANNELS
from actuator_sim.integrator import GAMMA, ros2_step
from actuator_sim.scenario import from_mapping
from actuator_sim.simulator import Simulator

ROOT = Path(__file__).resolve().parents[1]


def fd_jacobian(fun, x, scale):
    """Central finite differences, step 1e-6 of each state's scale."""
    f0 = fun(x)
    J = np.zeros((f0.size, x.size))
    for k in range(x.size):
        h = max(abs(x[k]), scale[k]) * 1e-6
        d = np.zeros_like(x)
        d[k] = h
        J[:, k] = (fun(x + d) - fun(x - d)) / (2 * h)
    return J


class FiniteDifferenceModel:
    """The same model with finite-difference Jacobians instead of the analytic ones."""

    def __init__(self, model):
        self.inner = model
        for name in ("state_names", "n_dyn", "scale", "output_names", "derivatives", "outputs",
                     "initial_state", "clamp"):
            setattr(self, name, getattr(model, name))

    def jacobian(self, x, u):
        return fd_jacobian(lambda z: self.inner.derivatives(z, u), x, self.scale)

    def output_jacobian(self, x):
        return fd_jacobian(self.inner.outputs, x, self.scale)


class NaiveEKF(ParameterEKF):
    """Baseline: finite-difference Jacobians, Phi = expm(F T_s) over the full state, filterpy's
    update; the state prediction and the scaling are ours (without them the unscaled filter
    diverges numerically on the stiff DDV, which is no baseline at all)."""

    def __init__(self, model, tuning, dt, implementation="numpy"):
        super().__init__(FiniteDifferenceModel(model), tuning, dt, update_method="filterpy",
                         implementation=implementation)

    def predict(self, dt, u):
        model, s, nd, n = self.model, self.scale, self.nd, self.n
        x = self.ekf.x * s
        F = np.zeros((n, n))
        F[:nd] = model.jacobian(x, u) * s / s[:nd, None]
        phi = scipy.linalg.expm(F * dt)
        phi[nd:, nd:] *= 1.0 - dt / self.tuning.t_para
        sd = s[:nd]
        work = x.copy()

        def f(xd):
            work[:nd] = xd * sd
            return model.derivatives(work, u) / sd

        w_inv = np.linalg.inv(np.eye(nd) - (GAMMA * dt) * F[:nd, :nd])
        xi = self.ekf.x.copy()
        xi[:nd] = ros2_step(xi[:nd], dt, f, w_inv)
        Q = np.concatenate((self._qd, self._qp)) * dt
        P = phi @ self.ekf.P @ phi.T + np.diag(Q)
        self.ekf.P = 0.5 * (P + P.T)
        self.ekf.x = xi


def data(seconds=3.0):
    sc = from_mapping({"duration": seconds, "seed": 3, "profile": {"type": "pilot", "amplitude": 0.01}})
    sim = Simulator(sc)
    fm = FrameMap(MEASUREMENT_CHANNELS)
    frames = [sim.step().copy() for _ in range(sc.samples)]
    ddv = [fm.ddv(m) for m in frames]
    cyl = [fm.cylinder(m, 1, fm.spool_position(m)) for m in frames]
    return ddv, cyl, frames


def time_ours(model, tuning, samples, update_every=1, implementation="compiled"):
    t = tuning()
    t.update_every = update_every
    f = ParameterEKF(model(), t, 1e-3, implementation=implementation)
    t0 = time.perf_counter()
    for k, (z, u) in enumerate(samples):
        f.step(k * 1_000_000, z, u)
    return (time.perf_counter() - t0) / len(samples) * 1e6


def time_bank(frames, implementation):
    bank = FilterBank(FILTERS, 1e-3, default_tunings(), implementation=implementation)
    names = list(MEASUREMENT_CHANNELS)
    t0 = time.perf_counter()
    for k, m in enumerate(frames):
        bank.process(k * 1_000_000, names, m)
    return (time.perf_counter() - t0) / len(frames) * 1e6


def time_naive(model, tuning, samples, n=300):
    f = NaiveEKF(model(), tuning(), 1e-3, implementation="numpy")
    t0 = time.perf_counter()
    for k, (z, u) in enumerate(samples[:n]):
        f.step(k * 1_000_000, z, u)
    return (time.perf_counter() - t0) / n * 1e6


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--live-seconds", type=float, default=0.0)
    a = ap.parse_args()
    ddv, cyl, frames = data()
    rows = []
    time_ours(DdvFilterModel, ddv_tuning, ddv[:10])  # load the compiled kernels before timing
    for name, model, tuning, samples, target, dsp in (("DDV (21 states)", DdvFilterModel, ddv_tuning, ddv, 20, 5000),
                                                        ("cylinder (9 states)", CylinderFilterModel, cylinder_tuning,
                                                         cyl, 10, 2000)):
        comp, ref, naive = [], [], []
        for _ in range(a.repeats):  # interleaved, so that a busy moment hits all three alike
            comp.append(time_ours(model, tuning, samples))
            ref.append(time_ours(model, tuning, samples, implementation="numpy"))
            naive.append(time_naive(model, tuning, samples))
        rows.append((name, *(statistics.median(v) for v in (comp, ref, naive)), target, dsp))
    print(f"EKF full step cost, median of {a.repeats} runs over 3 s of 1 kHz data (us per step):")
    print(f"  {'filter':22s} {'compiled':>9s} {'numpy':>8s} {'naive':>9s} {'numpy/compiled':>15s} {'target':>7s} "
          f"{'DSP cycle/compiled':>19s}")
    for name, comp, ref, naive, target, dsp in rows:
        print(f"  {name:22s} {comp:9.1f} {ref:8.1f} {naive:9.1f} {ref / comp:14.1f}x {target:6d}  {dsp / comp:18.0f}x")
    print("measurement update alone (numpy implementation), DDV filter (21 states, 8 outputs), us:")
    for method in ("lean", "filterpy"):
        f = ParameterEKF(DdvFilterModel(), ddv_tuning(), 1e-3, update_method=method, implementation="numpy")
        for k, (z, u) in enumerate(ddv[:200]):
            f.step(k * 1_000_000, z, u)
        z = ddv[200][0]
        reps = []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            for _ in range(500):
                f.update(z)
            reps.append((time.perf_counter() - t0) / 500 * 1e6)
        print(f"  {method:22s} {statistics.median(reps):8.1f}")
    print("per 1 kHz sample with ekf_node's update cycles (state every sample, covariance + update every N):")
    for name, model, tuning, samples, n in (
            (f"DDV, N = {UPDATE_EVERY['ddv']}", DdvFilterModel, ddv_tuning, ddv, UPDATE_EVERY["ddv"]),
            (f"DDV, N = {PAPER_UPDATE_EVERY['ddv']} (paper)", DdvFilterModel, ddv_tuning, ddv,
             PAPER_UPDATE_EVERY["ddv"]),
            (f"cylinder, N = {UPDATE_EVERY['cylinder']}", CylinderFilterModel, cylinder_tuning, cyl,
             UPDATE_EVERY["cylinder"])):
        comp = statistics.median(time_ours(model, tuning, samples, n) for _ in range(a.repeats))
        ref = statistics.median(time_ours(model, tuning, samples, n, "numpy") for _ in range(a.repeats))
        print(f"  {name:22s} compiled {comp:6.1f}, numpy {ref:6.1f} us per sample ({ref / comp:.1f}x)")
    print("FilterBank.process per 1 kHz frame (ddv, cyl1, cyl2 at ekf_node's cycles; fdi_analyze's offline path):")
    comp = statistics.median(time_bank(frames, "compiled") for _ in range(a.repeats))
    ref = statistics.median(time_bank(frames, "numpy") for _ in range(a.repeats))
    print(f"  {'3 filters':22s} compiled {comp:6.1f}, numpy {ref:6.1f} us per frame ({ref / comp:.1f}x)")
    if a.live_seconds > 0:
        cpu = node_cpu("actuator_ekf", "ekf_node", a.live_seconds, 71)
        print(f"ekf_node CPU on a live 1 kHz stream (3 filters): {cpu:.2f} core")
    return 0


if __name__ == "__main__":
    sys.exit(main())
