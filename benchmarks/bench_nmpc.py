"""Lyapunov-constrained NMPC step time: fast (condensed RTI) vs warm-started IPOPT vs paper style.

    python benchmarks/bench_nmpc.py [--seconds 20]

On the paper's Table 2 Lissajous, 20 intervals over 1 s, with the model identified from the real
M100 flight Test2 (../shared/data/m100; the synthetic M100-like model if it is absent), delay
handling and the Lyapunov constraint included, all three in the same run:

- fast: quadsyn's default, one condensed Gauss-Newton SQP step per control step (compiled C,
  DAQP QP);
- ipopt: the same NLP solved to convergence by IPOPT, warm-started from the shifted solution;
- paper style: a CasADi Opti problem of the same horizon on the delay-free model, solved by
  IPOPT with default options every step (no warm start), as in the paper's implementation.

Prints per-step median / p95 / max (ms), the ratios to fast, and the closed-loop RMSE of fast
and ipopt per axis.
"""

import argparse
import time
import warnings
from pathlib import Path

import casadi as ca
import numpy as np

from quadsyn.controllers.lyapunov_nmpc_controller import LyapunovNMPC
from quadsyn.logs.flightlog import DataWarning
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import Lissajous
from quadsyn.sim.rk4 import rk4_step

TEST2 = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "m100" / "Test2.mat"
REF = Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0])
X0 = np.array([0, 0, 1, 0, 0, 0, 0, 0.0])
AUX = dict(auxiliary="dyn", gamma=np.ones(4), rho=0.0, K1=np.ones(4),
           K2=np.array([2.0, 2, 2, 10]), K3=np.ones(4), K4=np.ones(4))
CFG = dict(horizon_s=1.0, steps=20, Q=[2, 2, 2, 10], R=[0.1] * 4,
           u_min=[-3.5, -3.5, -3, -11.5], u_max=[3.5, 3.5, 3, 11.5], du_max=[0.5, 0.5, 0.5, 2.0],
           lyapunov=AUX)


def model():
    if TEST2.is_file():
        from quadsyn.identify.fit import IdentifyOptions, identify
        from quadsyn.logs.readers import read_log
        warnings.simplefilter("ignore", DataWarning)
        return identify([read_log(TEST2)], IdentifyOptions()).model, "identified from M100 Test2"
    from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS
    return VelocityModel(TRUE_PARAMS, TRUE_DELAY), "synthetic M100-like"


class PaperStyle:
    """Opti + IPOPT with default options, rebuilt guesses every step, delay-free model."""

    level, name = "velocity", "paper"

    def __init__(self, m: VelocityModel, N=20, h=0.05):
        self.period, self.N, self.h = h, N, h
        opti = ca.Opti()
        X, U = opti.variable(8, N + 1), opti.variable(4, N)
        self.x0, self.ref = opti.parameter(8), opti.parameter(4, N + 1)
        f = lambda x, u: m.f_casadi(x, u)  # noqa: E731
        opti.subject_to(X[:, 0] == self.x0)
        cost = 0
        for k in range(N):
            opti.subject_to(X[:, k + 1] == rk4_step(f, X[:, k], U[:, k], h))
            e = self.ref[:, k] - X[:4, k]
            cost += ca.sumsqr(ca.sqrt(ca.DM(CFG["Q"])) * e) + 0.1 * ca.sumsqr(U[:, k])
        cost += ca.sumsqr(ca.sqrt(ca.DM(CFG["Q"])) * (self.ref[:, N] - X[:4, N]))
        opti.subject_to(opti.bounded(np.array(CFG["u_min"]), U, np.array(CFG["u_max"])))
        opti.minimize(cost)
        opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes"})
        self.opti, self.U = opti, U
        self.diagnostics = {}

    def reset(self):
        pass

    def __call__(self, t, x, ref):
        p, _, _ = ref.eval(t + np.arange(self.N + 1) * self.h)
        self.opti.set_value(self.x0, x)
        self.opti.set_value(self.ref, p.T)
        sol = self.opti.solve()
        return np.array(sol.value(self.U[:, 0])).ravel()


def stats(ms):
    return np.median(ms), np.percentile(ms, 95), ms.max()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0)
    args = ap.parse_args()
    m, source = model()
    print(f"model: {source}; delays {np.round(m.delay_s, 3).tolist()} s; "
          f"{args.seconds:g} s of the Table 2 Lissajous")
    runs = {}
    for name, ctrl in (("fast", LyapunovNMPC("fast", m, solver="fast", **CFG)),
                       ("ipopt", LyapunovNMPC("ipopt", m, solver="ipopt", **CFG)),
                       ("paper style", PaperStyle(m))):
        duration = args.seconds if name != "paper style" else min(args.seconds, 5.0)
        tic = time.perf_counter()
        runs[name] = simulate(m, ctrl, REF, X0, duration, 0.01)
        print(f"  {name}: {time.perf_counter() - tic:.1f} s wall")
    base = np.median(runs["fast"].step_time_s)
    print(f"\n{'solver':<14}{'median ms':>10}{'p95 ms':>9}{'max ms':>9}{'x fast':>9}")
    for name, r in runs.items():
        med, p95, mx = stats(r.step_time_s[1:] * 1e3)   # the first step is the cold start
        print(f"{name:<14}{med:>10.3f}{p95:>9.3f}{mx:>9.2f}{med / (base * 1e3):>9.2f}")
    rf, ri = runs["fast"], runs["ipopt"]
    rm = lambda r: np.sqrt(np.mean(r.error ** 2, axis=0))  # noqa: E731
    print("\nRMSE x, y, z, psi   fast:", np.round(rm(rf), 4).tolist(),
          " ipopt:", np.round(rm(ri), 4).tolist(),
          " |diff| max:", f"{np.abs(rm(rf) - rm(ri)).max():.4f}")
    for name in ("fast", "ipopt"):
        d = runs[name].diagnostics
        print(f"{name}: Lyapunov active {sum(x['lyapunov_active'] for x in d)}/{len(d)} steps, "
              f"relaxed {sum(x['lyapunov_relaxed'] for x in d)}, "
              f"fallbacks {sum(x['fallback'] for x in d)}")


if __name__ == "__main__":
    main()
