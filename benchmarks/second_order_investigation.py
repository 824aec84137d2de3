"""Why structure second_order does not beat ARX(2, 2) on Test2 -> Test4 (issue 10, item 5).

    python benchmarks/second_order_investigation.py      (about two minutes)

Prints, from the real DJI M100 flights in ../shared/data/m100:

1. per axis the frequency response of the two models fitted on Test2 (gain and phase at five
   frequencies) and their static gain and effective low-frequency lag;
2. structural variants fitted by output error on Test2 and on pooled Test1-3, scored on Test4:
   a numerator zero (1 + z s) with the delay, a constant input bias per axis, both; the filter
   lambda; least squares without the output-error refinement;
3. model choice by criteria on the training flights only: leave-one-flight-out
   cross-validation within Test1-3, and Test2 -> Test1 / Test3 (flights of the same kind as the
   training one);
4. a diagnostic that is NOT a remedy (it fits on the validation flight): second_order fitted on
   Test4 itself, to show what an LTI model of this class can reach there and with what lag.
"""

import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from quadsyn.identify.baselines import arx_fit, baselines
from quadsyn.identify.filters import delayed_grid, recurrence
from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.identify.freerun import pooled_metrics
from quadsyn.logs.flightlog import DataWarning
from quadsyn.logs.readers import read_log
from quadsyn.models.velocity import C_INDEX, M_INDEX

M100 = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "m100"
AXES = ("u_l", "u_m", "u_n", "omega")
PAIRS = ((0, 8), (2, 10), (4, 12), (7, 17))


def rmse_of(model, logs):
    m, _ = pooled_metrics(model, logs)
    return np.array(list(m["rmse"].values()))


def arx_rmse(train, val):
    return np.array(list(baselines(train, val)["arx22"]["validation"]["rmse"].values()))


def row(label, v):
    print(f"{label:<46}" + "".join(f"{x:8.4f}" for x in v) + f"{np.mean(v):8.4f}")


def simulate_general(log, axis, j, m, c, tau, z=0.0, b=0.0):
    """Free run of j y'' + m y' + c y = (1 + z d/dt) (u(t - tau) + b) from y(0), y'(0) = 0.

    Controllable form xi'' = (u - m xi' - c xi) / j, y = xi + z xi', solved exactly per mode
    under the delayed zero-order hold (as second_order.simulate_axis2, plus the zero).
    """
    root = np.sqrt(complex(m * m - 4 * j * c))
    if abs(root) < 1e-6 * m:
        root = 1e-6 * m
    lam = np.array([(-m + root) / (2 * j), (-m - root) / (2 * j)])
    V = np.array([[1.0, 1.0], lam])
    w0 = np.linalg.solve(V, np.array([log.mu[0, axis], 0.0], complex))
    beta = np.linalg.solve(V, np.array([0.0, 1.0 / j], complex))
    u = log.mu_ref[:, axis] + b
    g, ug = delayed_grid(log.t, u, tau, u[0], (log.pre_t, log.pre_mu_ref[:, axis] + b))
    at = np.searchsorted(g, log.t)
    y = np.zeros(log.n)
    for i in range(2):
        x = -lam[i] * np.diff(g)
        w = recurrence(x, np.expm1(-x) / lam[i] * beta[i] * ug[:-1], w0[i])
        y += ((1.0 + z * lam[i]) * w[at]).real
    return y


def fit_variant(train, axis, start, free):
    """Output error over (j, m, c, tau) and the extra terms in ``free`` (z, b)."""
    names = ["j", "m", "c", "tau", *free]
    lo = {"j": 1e-5, "m": 1e-6, "c": 1e-6, "tau": 0.0, "z": -2.0, "b": -1.0}
    hi = {"j": 10.0, "m": 10.0, "c": 10.0, "tau": 2.0, "z": 2.0, "b": 1.0}
    x0 = [*start, *([0.0] * len(free))]

    def res(p):
        kw = dict(zip(names, p))
        return np.concatenate([simulate_general(g, axis, **kw) - g.mu[:, axis] for g in train])

    r = least_squares(res, x0, bounds=([lo[n] for n in names], [hi[n] for n in names]),
                      x_scale="jac", diff_step=1e-4)
    return dict(zip(names, r.x))


def main():
    warnings.simplefilter("ignore", DataWarning)
    L = {n: read_log(M100 / f"{n}.mat") for n in ("Test1", "Test2", "Test3", "Test4")}
    t2, t4 = [L["Test2"]], [L["Test4"]]
    t123 = [L["Test1"], L["Test2"], L["Test3"]]
    so = identify(t2, IdentifyOptions(structure="second_order"))
    p, j2, d = so.model.params, so.model.j2, so.model.delay_s
    dt = float(np.mean(np.diff(L["Test2"].t)))

    print("1. frequency response of the Test2 fits (gain | phase deg)")
    freqs = (0.3, 1.0, 2.0, 4.0, 8.0)
    print(f"{'axis':<8}{'model':<14}{'static':>8}{'lag s':>8}"
          + "".join(f"{f'{w:g} rad/s':>16}" for w in freqs))
    for i, (a, b) in enumerate(PAIRS):
        a1, a2, b1, b2 = arx_fit(t2, i)
        for name in ("second_order", "ARX(2, 2)"):
            cells = []
            for w in freqs:
                s = 1j * w
                if name == "second_order":
                    G = np.exp(-s * d[i]) / (j2[i] * s * s + p[a] * s + p[b])
                else:
                    zz = np.exp(s * dt)
                    G = (b1 / zz + b2 / zz ** 2) / (1 - a1 / zz - a2 / zz ** 2)
                cells.append(f"{abs(G):7.3f} {np.degrees(np.angle(G)):7.1f} ")
            if name == "second_order":
                static, lag = 1 / p[b], p[a] / p[b] + d[i]
            else:
                static = (b1 + b2) / (1 - a1 - a2)
                # -d(phase)/d(omega) at omega -> 0: the effective low-frequency lag
                ws = 1e-3
                zz = np.exp(1j * ws * dt)
                lag = -np.angle((b1 / zz + b2 / zz ** 2) / (1 - a1 / zz - a2 / zz ** 2)) / ws
            print(f"{AXES[i]:<8}{name:<14}{static:8.3f}{lag:8.3f}" + "".join(cells))

    print(f"\n2. variants, free-run RMSE on Test4{'':13}" + "".join(f"{a:>8}" for a in AXES)
          + f"{'mean':>8}")
    row("ARX(2, 2), Test2", arx_rmse(t2, t4))
    row("ARX(2, 2), Test1-3 pooled", arx_rmse(t123, t4))
    for label, train in (("Test2", t2), ("Test1-3 pooled", t123)):
        base = identify(train, IdentifyOptions(structure="second_order"))
        bp = base.model.params
        for free in ((), ("z",), ("b",), ("z", "b")):
            out = []
            for i, (a, b) in enumerate(PAIRS):
                kw = fit_variant(train, i, [base.model.j2[i], bp[a], bp[b],
                                            base.model.delay_s[i]], free)
                y = simulate_general(L["Test4"], i, **kw)
                out.append(np.sqrt(np.mean((y - L["Test4"].mu[:, i]) ** 2)))
            extra = {(): "", ("z",): " + zero", ("b",): " + input bias",
                     ("z", "b"): " + zero + input bias"}[free]
            row(f"second_order{extra}, {label}", out)
    for lam in (0.5, 2.0, 4.0):
        r = identify(t2, IdentifyOptions(structure="second_order", filter_lambda=lam))
        row(f"second_order, filter_lambda {lam:g}, Test2", rmse_of(r.model, t4))
    r = identify(t2, IdentifyOptions(structure="second_order", refine="none"))
    row("second_order, least squares only, Test2", rmse_of(r.model, t4))

    print(f"\n3. training flights only{'':23}" + "".join(f"{a:>8}" for a in AXES) + f"{'mean':>8}")
    names = ("Test1", "Test2", "Test3")
    cands = {"second_order, output error": {"structure": "second_order"},
             "second_order, least squares only": {"structure": "second_order",
                                                  "refine": "none"},
             "diagonal (paper), output error": {"structure": "diagonal"}}
    for label, kw in cands.items():
        cv = [rmse_of(identify([L[n] for n in names if n != h], IdentifyOptions(**kw)).model,
                      [L[h]]) for h in names]
        row(f"LOFO-CV in Test1-3: {label}", np.mean(cv, axis=0))
    cv = [arx_rmse([L[n] for n in names if n != h], [L[h]]) for h in names]
    row("LOFO-CV in Test1-3: ARX(2, 2)", np.mean(cv, axis=0))
    for v in ("Test1", "Test3"):
        row(f"Test2 -> {v}: second_order", rmse_of(so.model, [L[v]]))
        row(f"Test2 -> {v}: ARX(2, 2)", arx_rmse(t2, [L[v]]))
    row("Test2 -> Test2 (training fit): second_order", rmse_of(so.model, t2))
    row("Test2 -> Test2 (training fit): ARX(2, 2)", arx_rmse(t2, t2))

    print("\n4. diagnostic only (fitted on the validation flight): second_order on Test4")
    o = identify(t4, IdentifyOptions(structure="second_order"))
    row("Test4 -> Test4: second_order", rmse_of(o.model, t4))
    lag4 = o.model.M_diagonal / o.model.C_diagonal + o.model.delay_s
    lag2 = p[M_INDEX] / p[C_INDEX] + d
    print(f"{'effective lag m/c + tau [s], Test4 fit':<46}" + "".join(f"{x:8.3f}" for x in lag4))
    print(f"{'effective lag m/c + tau [s], Test2 fit':<46}" + "".join(f"{x:8.3f}" for x in lag2))


if __name__ == "__main__":
    main()
