"""The second-order structure: per axis j mu_ddot + m mu_dot + c mu = mu_ref(t - tau).

The paper's model (eq. 20) is first order per axis, m mu_dot + c mu = mu_ref(t - tau). On the
M100 the horizontal response is second order (the attitude loop sits inside the velocity loop),
so this structure adds one coefficient j per axis [s^2] in front of the acceleration::

    j mu_ddot + m mu_dot + c mu = mu_ref(t - tau)                    (eq. S1)

With j, m, c > 0 both poles are stable (Routh-Hurwitz for a second-order polynomial); they are
complex when m^2 < 4 j c. As j -> 0 the axis becomes the paper's. Fitting follows the paper's
structure: a delay grid searched by free-run error of a filtered least-squares fit, then
output-error refinement of (j, m, c, tau).

Filtered least squares (eq. S2) passes eq. S1 through G = (lambda/(s + lambda))^2:
G[mu] = F[F[mu]], G[mu_dot] = F[D],
G[mu_ddot] = lambda (D - F[D]) - lambda^2 mu_dot(0) t e^{-lambda t},
with F the first-order filter and D = F[mu_dot] its exact filtered derivative (regressor.py).

The free run is exact per axis: eq. S1 in modal form (two first-order modes, complex for an
oscillatory axis) driven by the delayed zero-order hold of the commands.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from ..logs.flightlog import FlightLog
from .filters import delayed_grid, filter_foh, filter_zoh, recurrence
from .lsq import newey_west_covariance
from .regressor import filtered_derivative

J_MIN = 1e-5          # the smallest second-order coefficient the fit may reach [s^2]


def initial_rate(log: FlightLog, axis: int, k: int = 5) -> float:
    """mu_dot(0) as the least-squares slope over the first ``k`` samples."""
    t, y = log.t[:k], log.mu[:k, axis]
    return float(np.polyfit(t, y, 1)[0]) if t.shape[0] > 1 else 0.0


def simulate_axis2(log: FlightLog, axis: int, j: float, m: float, c: float, tau: float,
                   ydot0: float | None = None) -> np.ndarray:
    """Free run of eq. S1 from the measured mu(0) (and mu_dot(0)) under the delayed hold."""
    y0 = log.mu[0, axis]
    ydot0 = initial_rate(log, axis) if ydot0 is None else ydot0
    disc = m * m - 4.0 * j * c
    root = np.sqrt(complex(disc))
    if abs(root) < 1e-6 * m:                       # repeated pole: split it slightly
        root = 1e-6 * m
    lam = np.array([(-m + root) / (2 * j), (-m - root) / (2 * j)])
    # z = (mu, mu_dot) = V w with V = [[1, 1], [lam1, lam2]]; w_i' = lam_i w_i + beta_i u
    V = np.array([[1.0, 1.0], lam])
    w0 = np.linalg.solve(V, np.array([y0, ydot0], complex))
    beta = np.linalg.solve(V, np.array([0.0, 1.0 / j], complex))
    u = log.mu_ref[:, axis]
    g, ug = delayed_grid(log.t, u, tau, u[0], (log.pre_t, log.pre_mu_ref[:, axis]))
    h = np.diff(g)
    at = np.searchsorted(g, log.t)
    y = np.zeros(log.n)
    for i in range(2):
        x = -lam[i] * h                            # decay exponent, real part >= 0
        # exact ZOH step: w[k+1] = e^{lam h} w[k] + (e^{lam h} - 1)/lam beta u[k]
        w = recurrence(x, np.expm1(-x) / lam[i] * beta[i] * ug[:-1], w0[i])
        y += (V[0, i] * w[at]).real
    return y


def filtered_regression(log: FlightLog, axis: int, lam: float, tau: float):
    """Regressor (G[mu_ddot], G[mu_dot], G[mu]) and G[mu_ref(t - tau)] of eq. S2."""
    t, y = log.t, log.mu[:, axis]
    D = filtered_derivative(t, y, lam)
    FD = filter_foh(t, D, lam)
    Gdd = lam * (D - FD) - lam * lam * initial_rate(log, axis) * t * np.exp(-lam * t)
    Phi = np.column_stack([Gdd, FD, filter_foh(t, filter_foh(t, y, lam), lam)])
    Gu = filter_foh(t, filter_zoh(t, log.mu_ref[:, axis], lam, delay=tau), lam)
    return Phi, Gu


def _residuals(logs, axis, j, m, c, tau):
    if j <= 0 or m <= 0 or c <= 0:
        return np.concatenate([np.full(log.n, 1e3) for log in logs])
    return np.concatenate([simulate_axis2(log, axis, j, m, c, tau) - log.mu[:, axis]
                           for log in logs])


def _ls(logs, axis, lam, tau, first_order):
    rows = [filtered_regression(log, axis, lam, tau) for log in logs]
    Phi = np.vstack([r[0] for r in rows])
    y = np.concatenate([r[1] for r in rows])
    j, m, c = np.linalg.lstsq(Phi, y, rcond=None)[0]
    if not (j > J_MIN and m > 0 and c > 0):        # no usable second-order term: start from
        m, c = first_order                         # the first-order fit with a short lag
        j = max(J_MIN, 0.05 * m * m / c)
    return np.array([j, m, c])


def fit_axis(logs: list[FlightLog], axis: int, lam: float, first_order, grid: np.ndarray,
             delay=None, refine: bool = True, delay_max_s: float = 2.0) -> dict:
    """Delay search, filtered least squares and output error for one axis of eq. S1.

    Parameters
    ----------
    first_order : (float, float)
        The paper's (m, c) for the axis: the fallback start when eq. S2 gives no usable j.
    grid : ndarray
        Candidate delays (used when ``delay`` is None).
    delay : float, optional
        A fixed delay.

    Returns
    -------
    dict with j, m, c, tau, their standard errors (``stderr``: j, m, c, tau) and ``ls`` (the
    least-squares estimate before refinement).
    """
    if delay is None:
        errs, thetas = [], []
        for tau in grid:
            th = _ls(logs, axis, lam, tau, first_order)
            thetas.append(th)
            errs.append(np.sum(_residuals(logs, axis, *th, tau) ** 2))
        k = int(np.argmin(errs))
        theta, tau = thetas[k], float(grid[k])
    else:
        tau = float(delay)
        theta = _ls(logs, axis, lam, tau, first_order)
    ls = theta.copy()
    se = {"j": None, "m": None, "c": None, "tau": None}
    if refine:
        free = delay is None
        x0 = list(theta) + ([tau] if free else [])
        lo = [J_MIN, 1e-6, 1e-6] + ([0.0] if free else [])
        hi = [np.inf, np.inf, np.inf] + ([delay_max_s] if free else [])
        fun = (lambda p: _residuals(logs, axis, *p)) if free \
            else (lambda p: _residuals(logs, axis, *p, tau))
        res = least_squares(fun, np.clip(x0, lo, np.minimum(hi, 1e6)), bounds=(lo, hi),
                            x_scale="jac", diff_step=1e-4)
        theta = res.x[:3]
        if free:
            tau = float(res.x[3])
        cov = newey_west_covariance(res.jac, res.fun, segments=[log.n for log in logs])
        sd = np.sqrt(np.abs(np.diag(cov)))
        se = {"j": float(sd[0]), "m": float(sd[1]), "c": float(sd[2]),
              "tau": float(sd[3]) if free else None}
    return {"j": float(theta[0]), "m": float(theta[1]), "c": float(theta[2]), "tau": tau,
            "stderr": se, "ls": ls.tolist()}
