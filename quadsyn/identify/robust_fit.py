"""Robust nonlinear least squares on log-parameters, with standard errors (law recovery).

Parameters that must be positive (gains, model diagonals) are fitted as theta = log(value);
:func:`robust_fit` runs ``scipy.optimize.least_squares`` with a robust loss from one or more
starts, :func:`trimmed_lstsq` gives a first guess that a few far-off samples do not steer,
:func:`robust_stderr` the Gauss-Newton covariance on the inliers and :func:`std_errors` the
standard errors of the values (delta method).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

GROSS = 20.0                # residuals beyond 20 robust sigmas of a start: left out of pass 1
LOG_BOUND = 12.0            # every parameter within e^-12 .. e^12 (the fit works on logs)


def _robust_scale(r: np.ndarray, floor: float) -> float:
    """1.4826 MAD: the residual scale of the inliers (the robust loss's f_scale)."""
    return max(1.4826 * float(np.median(np.abs(r - np.median(r)))), floor)


def robust_fit(fun, starts, floor: float, max_nfev: int = 2000):
    """Robust least squares of ``fun(theta) -> residuals`` from each start (log-parameters).

    Two passes: the ``soft_l1`` loss (convex near the start) on the samples within ``GROSS``
    robust sigmas of the start's residual, then the ``cauchy`` loss on all samples from its
    solution, each with ``f_scale`` the robust scale of the residuals it starts from (a
    redescending loss: samples far off, a start-up transient or a glitch, stop pulling at all;
    soft_l1 alone still lets a few residuals of 1e3 sigmas drag the fit).
    The start with the lowest Cauchy cost at a common scale wins; returns (theta, scale).
    ``max_nfev`` caps each pass (a fit stopped by it keeps its residual, which the rule then
    judges: an unconverged fit can only fail to recover a law, never pass one falsely).
    """
    sols = []
    for x0 in starts:
        x = np.clip(x0, -LOG_BOUND + 1e-9, LOG_BOUND - 1e-9)
        r0 = fun(x)
        scale = _robust_scale(r0, floor)
        keep = np.abs(r0) <= GROSS * scale          # pass 1 without the gross outliers
        for loss, f in (("soft_l1", lambda th, keep=keep: fun(th)[keep]), ("cauchy", fun)):
            sol = least_squares(f, x, loss=loss, f_scale=scale, x_scale="jac",
                                max_nfev=max_nfev, bounds=(-LOG_BOUND, LOG_BOUND))
            x = sol.x
            scale = _robust_scale(fun(x), floor)
        sols.append((x, scale, fun(x)))
    common = min(sc for _, sc, _ in sols)
    costs = [float(np.sum(np.log1p((r / common) ** 2))) for _, _, r in sols]   # Cauchy rho
    x, scale, _ = sols[int(np.argmin(costs))]
    return x, scale


def trimmed_lstsq(A: np.ndarray, y: np.ndarray, passes: int = 3) -> np.ndarray:
    """Least squares refitted on the samples within 3 robust sigmas, regressor rows beyond
    ``GROSS`` robust sigmas of their column left out (a first guess that a few far-off samples,
    residuals or leverage points, do not steer)."""
    med = np.median(A, axis=0)
    spread = np.array([_robust_scale(A[:, i], 1e-12) for i in range(A.shape[1])])
    keep = np.all(np.abs(A - med) <= GROSS * spread, axis=1)
    if keep.sum() <= A.shape[1]:
        keep = np.ones(y.shape[0], bool)
    coef = np.zeros(A.shape[1])
    for _ in range(passes):
        coef = np.linalg.lstsq(A[keep], y[keep], rcond=None)[0]
        r = y - A @ coef
        keep = np.abs(r) <= 3 * _robust_scale(r[keep], 1e-12)
        if keep.sum() <= A.shape[1]:
            break
    return coef


def robust_stderr(fun, theta: np.ndarray, scale: float) -> np.ndarray:
    """Covariance of the log-parameters: s^2 (J'J)^-1 on the inliers (|r| <= 3 scale), J by
    central differences; inf where J'J is singular."""
    r = fun(theta)
    keep = np.abs(r) <= 3 * scale
    J = np.empty((r.shape[0], theta.shape[0]))
    for i in range(theta.shape[0]):
        h = 1e-6 * max(1.0, abs(theta[i]))
        e = np.zeros_like(theta)
        e[i] = h
        J[:, i] = (fun(theta + e) - fun(theta - e)) / (2 * h)
    J, rk = J[keep], r[keep]
    dof = max(rk.shape[0] - theta.shape[0], 1)
    s2 = float(rk @ rk) / dof
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        cov = np.full((theta.shape[0],) * 2, np.inf)
    return cov


def std_errors(values: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """Standard errors of exp(theta) from the covariance of theta (delta method)."""
    return np.abs(values) * np.sqrt(np.maximum(np.diag(cov), 0.0))
