"""Least squares with identifiability checks and autocorrelation-robust standard errors."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

COND_LIMIT = 1e6       # scaled condition number above which a parameter set is not identifiable
ZERO_COLUMN = 1e-9     # a regressor column this small (relative) is absent from the data


def newey_west_lags(n: int) -> int:
    """The usual automatic bandwidth floor(4 (n/100)^(2/9))."""
    return int(np.floor(4.0 * (n / 100.0) ** (2.0 / 9.0)))


def newey_west_covariance(J: np.ndarray, r: np.ndarray, lags: int | None = None,
                          segments: list[int] | None = None) -> np.ndarray:
    """Covariance of a least-squares estimate with autocorrelated residuals (Newey-West).

    cov = (J'J)^-1 S (J'J)^-1 with S = G_0 + sum_l w_l (G_l + G_l'), G_l = sum_t g_t g_{t-l}',
    g_t = J_t r_t and Bartlett weights w_l = 1 - l/(L+1). ``J`` is the Jacobian of the residuals
    (the regressor for linear least squares). Lagged products never cross the boundary between
    two logs (``segments`` gives their lengths).
    """
    n = J.shape[0]
    lags = newey_west_lags(n) if lags is None else lags
    g = J * r[:, None]
    keep = np.ones(n, bool)
    S = g.T @ g                                          # G_0
    starts = np.cumsum([0] + list(segments or [n]))[:-1]
    for lag in range(1, lags + 1):
        keep[:] = True
        for s in starts:
            keep[s:s + lag] = False                      # t - lag would be in the previous log
        G = g[lag:][keep[lag:]].T @ g[:-lag][keep[lag:]]
        S += (1.0 - lag / (lags + 1.0)) * (G + G.T)      # Bartlett weight
    H = np.linalg.pinv(J.T @ J)
    return H @ S @ H


@dataclass
class RowFit:
    """The least-squares fit of one row of eq. 20."""

    names: list[str]
    estimate: np.ndarray
    stderr: np.ndarray                      # NaN for parameters that were not estimated
    estimated: np.ndarray                   # bool mask
    residual: np.ndarray
    condition: float
    notes: list[str] = field(default_factory=list)


def fit_row(Phi: np.ndarray, y: np.ndarray, names: list[str],
            segments: list[int] | None = None, collinear_groups=()) -> RowFit:
    """Fit y = Phi theta, leaving out what the data cannot identify and saying why.

    Columns that are (numerically) zero are not excited or absent from the model (for example
    the offset terms when dx = dy = 0); groups of columns known to be identical up to scale
    (``collinear_groups``, e.g. p16 and p17 on omega^3) are fitted as one, assigned to the first
    parameter of the group. If the rest is still ill-conditioned (scaled condition number over
    ``COND_LIMIT``), the directions the data cannot see are reported and dropped one by one.
    """
    ncol = Phi.shape[1]
    notes: list[str] = []
    scale = np.linalg.norm(Phi, axis=0)
    est = scale > ZERO_COLUMN * max(scale.max(), 1e-300)
    for j in np.flatnonzero(~est):
        notes.append(f"{names[j]}: its regressor is zero in the data (not excited, or the "
                     "point-of-interest offset that multiplies it is zero)")
    for group in collinear_groups:
        idx = [names.index(g) for g in group if g in names]
        live = [j for j in idx if est[j]]
        if len(live) > 1:
            for j in live[1:]:
                est[j] = False
            notes.append(f"{', '.join(names[j] for j in live)} multiply the same regressor; "
                         f"only their combination is identifiable, reported as {names[live[0]]} "
                         f"with {', '.join(names[j] for j in live[1:])} = 0")
    cond = np.inf
    while est.any():
        cols = np.flatnonzero(est)
        A = Phi[:, cols] / scale[cols]                   # column scaling: condition is unit-free
        sv = np.linalg.svd(A, compute_uv=False)
        cond = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
        if cond <= COND_LIMIT:
            break
        _, _, Vt = np.linalg.svd(A, full_matrices=False)
        worst = cols[int(np.argmax(np.abs(Vt[-1])))]
        est[worst] = False
        notes.append(f"{names[worst]}: not identifiable from these logs (scaled condition number "
                     f"{cond:.3g} > {COND_LIMIT:g}); fixed to 0")
    theta = np.zeros(ncol)
    se = np.full(ncol, np.nan)
    cols = np.flatnonzero(est)
    if cols.size:
        A = Phi[:, cols]
        sol, *_ = np.linalg.lstsq(A, y, rcond=None)     # pi = Phi^+ Omega
        theta[cols] = sol
        r = y - A @ sol
        se[cols] = np.sqrt(np.diag(newey_west_covariance(A, r, segments=segments)))
    else:
        r = y.copy()
    return RowFit(list(names), theta, se, est, y - Phi @ theta, float(cond), notes)
