"""Is the identified model good enough? One line per axis, from three questions.

1. **Residual tests** on the validation logs' free-run residual e and command u (the pooled
   correlations of :mod:`quadsyn.identify.residuals`, N samples, lags 1..L):

   * whiteness, Ljung–Box: Q = N (N + 2) sum_{k=1..L} r_ee(k)^2 / (N - k) ~ chi2(L);
   * independence from the command: S = N sum_{k=0..L} r_ue(k)^2 ~ chi2(L + 1), with u and
     e first filtered by the same AR(:data:`PREWHITEN_ORDER`) whitening filter of u (Box and
     Jenkins' prewhitening: the cross-correlation of a white series with any independent one
     has variance 1/N; of two coloured ones it has not, and the unfiltered test refuses
     every model);

   each passed when its p-value is at least :data:`ALPHA`. A free-run residual of a real flight
   is rarely white (wind and the vehicle's own loops colour it, which the disturbance model
   carries); a residual correlated with the command is a model that misses dynamics.
2. **Against the baselines** on the validation logs: the model's free-run RMSE against
   ARX(2, 2) and against "response = command" (mu = mu_ref, the vehicle does what it is told).
   A model that loses to the second is worse than no model on that axis.
3. **Excitation**: the range of the commands and velocities the identification logs hold
   against the body-frame velocity each scenario's reference asks for; beyond it (by more than
   :data:`EXTRAPOLATION_MARGIN`) the model is extrapolated.
"""

from __future__ import annotations

import numpy as np

from ..models.velocity import AXES

ALPHA = 0.05           # the tests' level
PREWHITEN_ORDER = 10   # AR order of the command's whitening filter (1/3 s at 30 Hz)
MAX_LAG = 30
RANGE_PERCENTILES = (0.5, 99.5)   # the identification range: spikes of a single sample excluded
EXTRAPOLATION_MARGIN = 0.1        # a demand beyond the range by more than 10 % of its larger
#   bound is extrapolation; inside that, the difference between two flights of the same plan


def ljung_box(r_ee, n: int) -> tuple[float, float]:
    """(Q, p-value) of the Ljung–Box test on the autocorrelation ``r_ee`` (lag 0 first)."""
    r = np.asarray(r_ee, float)[1:]
    k = np.arange(1, r.shape[0] + 1)
    q = n * (n + 2) * np.sum(r ** 2 / (n - k))
    from scipy.special import chdtrc  # P(chi2(k) > x); here: scipy.special is slow to import
    return float(q), float(chdtrc(r.shape[0], q))


def cross_test(r_ue, n: int) -> tuple[float, float]:
    """(S, p-value) of the command-residual independence test on ``r_ue`` (lags 0..L)."""
    r = np.asarray(r_ue, float)
    s = n * np.sum(r ** 2)
    from scipy.special import chdtrc
    return float(s), float(chdtrc(r.shape[0], s))


def prewhitened_cross(logs, sims, axis: int, order: int = PREWHITEN_ORDER,
                      max_lag: int = MAX_LAG) -> tuple[np.ndarray, int]:
    """(r_ue at lags 0..max_lag, N) of the free-run residual and the command of ``axis``, both
    filtered by the AR whitening filter a(q) of the command, u[k] = sum a_i u[k-i] + w[k]
    (least squares pooled over the logs, no row across two logs)."""
    us = [g.mu_ref[:, axis] - g.mu_ref[:, axis].mean() for g in logs]
    es = [g.mu[:, axis] - s[:, axis] for g, s in zip(logs, sims)]
    es = [e - e.mean() for e in es]
    rows = [(np.column_stack([u[order - i:u.shape[0] - i] for i in range(1, order + 1)]),
             u[order:]) for u in us if u.shape[0] > 2 * order]
    if not rows:
        return np.zeros(max_lag + 1), 0
    a = np.linalg.lstsq(np.vstack([r[0] for r in rows]), np.concatenate([r[1] for r in rows]),
                        rcond=None)[0]

    def whiten(x):                      # w[k] = x[k] - sum a_i x[k-i]
        return x[order:] - sum(a[i - 1] * x[order - i:x.shape[0] - i] for i in range(1, order + 1))

    pairs = [(whiten(u), whiten(e)) for u, e in zip(us, es) if u.shape[0] > 2 * order]
    ue = np.zeros(max_lag + 1)
    for w, f in pairs:
        for k in range(min(max_lag + 1, w.shape[0])):
            ue[k] += w[:w.shape[0] - k] @ f[k:]
    w2 = sum(w @ w for w, _ in pairs)
    f2 = sum(f @ f for _, f in pairs)
    n = sum(w.shape[0] for w, _ in pairs)
    return (ue / np.sqrt(w2 * f2) if w2 > 0 and f2 > 0 else ue), n


def excitation(logs) -> dict:
    """Per axis, the [low, high] of the logged command and velocity (RANGE_PERCENTILES)."""
    out = {}
    for i, a in enumerate(AXES):
        cmd = np.concatenate([g.mu_ref[:, i] for g in logs])
        vel = np.concatenate([g.mu[:, i] for g in logs])
        out[a] = {"command": [float(v) for v in np.percentile(cmd, RANGE_PERCENTILES)],
                  "velocity": [float(v) for v in np.percentile(vel, RANGE_PERCENTILES)]}
    return out


def body_demand(p: np.ndarray, dp: np.ndarray) -> dict:
    """Per axis, the [low, high] of the body-frame velocity a reference asks for: its world
    velocity ``dp`` (x, y, z, psi rates) rotated by its own heading p[:, 3] (eq. 2 inverted)."""
    c, s = np.cos(p[:, 3]), np.sin(p[:, 3])
    body = np.column_stack([c * dp[:, 0] + s * dp[:, 1], -s * dp[:, 0] + c * dp[:, 1],
                            dp[:, 2], dp[:, 3]])
    return {a: [float(body[:, i].min()), float(body[:, i].max())] for i, a in enumerate(AXES)}


def outside(identified, demand) -> bool:
    """True when the range ``demand`` = [lo, hi] leaves ``identified`` = [lo, hi] by more than
    :data:`EXTRAPOLATION_MARGIN` of the identified range's larger bound: the one rule of
    extrapolation, for identify's scenarios and validate's flown commands alike."""
    lo, hi = identified
    slack = EXTRAPOLATION_MARGIN * max(abs(lo), abs(hi))
    return demand[0] < lo - slack or demand[1] > hi + slack


def adequacy(metrics: dict, val, val_sims, ranges: dict, demands: dict) -> dict:
    """Per axis: the residual tests, the baseline comparison, the excitation check, and the
    ``flags`` (sentences) where the model falls short.

    ``metrics`` is identify's metrics (``validation``, ``baselines``, ``residuals``), ``val``
    and ``val_sims`` the validation logs and their free runs; ``ranges`` :func:`excitation` of
    the training logs; ``demands`` scenario name -> :func:`body_demand`."""
    res = metrics.get("residuals", {}).get("validation", {})
    model = metrics["validation"]["rmse"]
    base = metrics.get("baselines", {})
    n_val = sum(g.n for g in val)
    out = {}
    for i, a in enumerate(AXES):
        row, flags = {}, []
        if a in res and val:
            q, pq = ljung_box(res[a]["r_ee"], n_val)
            r_ue, n_w = prewhitened_cross(val, val_sims, i)
            s, ps = cross_test(r_ue, n_w)
            row["whiteness"] = {"Q": q, "p": pq, "passed": pq >= ALPHA}
            row["independence"] = {"S": s, "p": ps, "passed": ps >= ALPHA}
            if ps < ALPHA:
                flags.append(f"the residual is correlated with the command (p = {ps:.2g}): "
                             "dynamics the model misses")
        rm = model[f"{a}"] if a in model else None
        for key, label in (("arx22", "ARX(2, 2)"), ("command", "response = command")):
            if rm is not None and "validation" in base.get(key, {}):
                other = base[key]["validation"]["rmse"][a]
                row[key] = {"rmse": other, "model_rmse": rm, "model_wins": rm <= other}
                if rm > other:
                    flags.append(f"loses to {label} on the validation data (RMSE {rm:.3g} "
                                 f"against {other:.3g})")
        lo, hi = min(ranges[a]["command"][0], ranges[a]["velocity"][0]), \
            max(ranges[a]["command"][1], ranges[a]["velocity"][1])
        beyond = {name: d[a] for name, d in demands.items() if outside((lo, hi), d[a])}
        row["excitation"] = {"identified": [lo, hi], "demand": {n: d[a] for n, d in
                                                                demands.items()},
                             "beyond": sorted(beyond)}
        for name, (dlo, dhi) in sorted(beyond.items()):
            flags.append(f"scenario {name} asks for {dlo:.3g} to {dhi:.3g} where the "
                         f"identification data spans {lo:.3g} to {hi:.3g}: extrapolated")
        row["flags"] = flags
        out[a] = row
    return out
