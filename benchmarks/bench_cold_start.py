"""Cold starts of the ``fast`` Lyapunov NMPC: the first step from 20 different initial states.

For each start (positions up to 2 m and yaw up to 1 rad off the Table 2 Lissajous, velocities up
to 1 m/s, seed 7) the controller is reset and takes its first step, with the former cold guess
(every node at the measured state, the feedforward inputs; 20 Gauss-Newton iterations) and with
the roll-out of the auxiliary law (iterations until the input step is below 1e-4, at most 20),
interleaved start by start. Printed per method: the first-step time (median, max), the
iterations, the fallbacks (iteration budget; and how many steps would miss a deadline of one
control period, 50 ms), and the distance of the first input from ipopt's converged one.

Run: python benchmarks/bench_cold_start.py
"""

from __future__ import annotations

import numpy as np

from quadsyn.controllers.lyapunov_nmpc_controller import LyapunovNMPC
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.references import Lissajous
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

MODEL = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
TABLE2 = Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0])
AUX = dict(auxiliary="dyn", gamma=np.ones(4), rho=0.0, K1=np.ones(4),
           K2=np.array([2.0, 2, 2, 10]), K3=np.ones(4), K4=np.ones(4))
BASE = dict(horizon_s=1.0, steps=20, Q=[2, 2, 2, 10], R=[0.1] * 4, lyapunov=AUX,
            u_min=[-3.5, -3.5, -3, -11.5], u_max=[3.5, 3.5, 3, 11.5], du_max=[0.5, 0.5, 0.5, 2])


def starts(n=20, seed=7):
    rng = np.random.default_rng(seed)
    p0, _, _ = TABLE2.eval(np.array([0.0]))
    out = []
    for _ in range(n):
        x = np.zeros(8)
        x[:3] = p0[0, :3] + rng.uniform(-2, 2, 3)
        x[3] = rng.uniform(-1, 1)
        x[4:7] = rng.uniform(-1, 1, 3)
        x[7] = rng.uniform(-0.5, 0.5)
        out.append(x)
    return out


def first_step(ctrl, x):
    ctrl.reset()
    u = ctrl(0.0, x, TABLE2)
    d = ctrl.diagnostics
    return u, d["solve_time_s"], d["iterations"], d["fallback"]


def main():
    ctrls = {"nodes (before)": LyapunovNMPC("nmpc", MODEL, **BASE, cold_start="nodes",
                                            warmup_tol=0.0),
             "roll-out (after)": LyapunovNMPC("nmpc", MODEL, **BASE)}
    ipopt = LyapunovNMPC("nmpc_ipopt", MODEL, **BASE, solver="ipopt")
    for c in ctrls.values():                        # first call loads everything
        first_step(c, starts(1)[0])
    rows = {k: [] for k in ctrls}
    for x in starts():
        u_ref, *_ = first_step(ipopt, x)
        for name, c in ctrls.items():
            u, t, it, fb = first_step(c, x)
            rows[name].append((t, it, fb, np.abs(u - u_ref).max()))
    budget = ctrls["roll-out (after)"].period
    base = np.median([r[0] for r in rows["nodes (before)"]])
    print(f"20 cold starts, first step of the fast NMPC (budget {budget * 1e3:.0f} ms)")
    print(f"{'guess':18s} {'median ms':>9s} {'max ms':>7s} {'ratio':>6s} {'iters':>9s} "
          f"{'fallbacks':>9s} {'> budget':>8s} {'max |u0 - ipopt|':>16s}")
    for name, r in rows.items():
        t = np.array([v[0] for v in r])
        it = [v[1] for v in r]
        print(f"{name:18s} {np.median(t) * 1e3:9.2f} {t.max() * 1e3:7.2f} "
              f"{np.median(t) / base:6.2f} {min(it):>4d}-{max(it):<4d} "
              f"{sum(v[2] for v in r):9d} {int(np.sum(t > budget)):8d} "
              f"{max(v[3] for v in r):16.2e}")


if __name__ == "__main__":
    main()
