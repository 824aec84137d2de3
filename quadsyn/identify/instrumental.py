"""Instrumental variables for closed-loop logs: the desired trajectory as the instrument.

Under feedback the command u reacts to the disturbance d the loop rejects, and the measured
velocity y carries d too, so the filtered least squares of eq. 20 (regressors from y, target
from u) and the free-run fit of y on u are biased: on a closed-loop log the delays come out too
long and the lags too short. The desired trajectory r is exogenous (it does not react to d), so
anything computed from r alone is a valid instrument. Per axis and log:

1. first stage: the reference-explained command u_hat = Z_r beta, the least-squares projection
   of u onto reference signals Z_r of the axis' own channels (horizontal axes: the desired
   body velocity and displacement in x and y, rotated with the desired yaw; u_n: z; omega: yaw),
   each raw and through a Laguerre basis (eq. I5), plus a constant                     (eq. I1)
2. instruments: the noise-free response of the current model to u_hat,
   y_hat = G(m, c, tau) u_hat, and its filtered regressors z = (D[y_hat], F[y_hat]) in place of
   the measured (D[y], F[y]) of eq. 20                                                 (eq. I2)
3. IV estimate (m, c) = (Z' Phi)^-1 Z' Omega, iterated three times from the least-squares
   start, each time with y_hat from the latest estimate                                (eq. I3)
4. delay search: on the same grid as least squares, keep the delay whose IV model has the least
   error ||y - G(theta_IV(tau), tau) u_hat||^2: the noise-free part of u explains y without the
   feedback correlation (the second stage of the two-stage method)                     (eq. I4)
5. output-error refinement of (m, c, tau) on that criterion.

References: Soderstrom and Stoica, "Instrumental variable methods for system identification"
(1983), ch. 8 on closed-loop instruments; Van den Hof and Schrama, "An indirect method for
transfer function estimation from closed loop data", Automatica 29 (1993) (two-stage method).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.optimize import least_squares

from ..errors import LogError
from ..logs.flightlog import FlightLog
from .filters import filter_foh, filter_zoh
from .freerun import simulate_axis
from .lsq import newey_west_covariance
from .regressor import filtered_derivative

LAGUERRE_POLE = 3.0                  # rad/s: pole of the Laguerre basis of eq. I5
LAGUERRE_ORDER = 10
IV_ITERATIONS = 3
WEAK_R2 = 0.1                         # first-stage R^2 below this: the reference does not excite


def laguerre(t: np.ndarray, x: np.ndarray, pole: float | None = None,
             order: int | None = None) -> list:
    """Laguerre outputs of x: L_0 = F_a[x], L_(k+1) = L_k - 2 F_a[L_k]   (eq. I5).

    F_a = a/(s + a); (s - a)/(s + a) = 1 - 2 F_a is the all-pass that cascades the basis, which
    represents delayed responses (the closed loop's) far better than a bank of lags.
    """
    a = LAGUERRE_POLE if pole is None else pole
    out = [filter_foh(t, x, a)]
    for _ in range((LAGUERRE_ORDER if order is None else order) - 1):
        out.append(out[-1] - 2.0 * filter_foh(t, out[-1], a))
    return out


# reference channels per axis (the kinematic controller is decoupled per world axis; the
# horizontal plane is rotated into the body): 0-3 desired body velocity, 4-7 displacement
AXIS_CHANNELS = ((0, 1, 4, 5), (0, 1, 4, 5), (2, 6), (3, 7))


def reference_channels(log: FlightLog) -> np.ndarray:
    """Desired body velocity and displacement from the start, shape (N, 8), reference only."""
    if log.desired is None:
        raise LogError(f"{log.source}: identify.estimator instrumental needs the desired "
                       "trajectory x_d, y_d, z_d, psi_d in every training log; this log has none")
    t, hd = log.t, log.desired
    rate = np.column_stack([np.gradient(hd[:, i], t) for i in range(4)])
    c, s = np.cos(hd[:, 3]), np.sin(hd[:, 3])
    rot = lambda v: np.column_stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1],  # noqa: E731
                                     v[:, 2], v[:, 3]])
    # the body frame of the desired yaw keeps the instrument free of the measured one
    return np.hstack([rot(rate), rot(hd - hd[0])])


def reference_bank(log: FlightLog, axis: int, channels: np.ndarray | None = None) -> np.ndarray:
    """Z_r of eq. I1 for one axis: its reference channels, raw and through the Laguerre basis
    of eq. I5, and a constant, shape (N, k). Few columns on purpose: every column of the first
    stage also fits a share of the noise, which leaks back into the instrument."""
    ch = reference_channels(log) if channels is None else channels
    cols = [np.ones_like(log.t)]
    for j in AXIS_CHANNELS[axis]:
        x = ch[:, j]
        if np.ptp(x) <= 1e-9 * max(1.0, np.abs(x).max()):
            continue                                          # constant: carries nothing
        cols.append(x)
        cols += laguerre(log.t, x)
    return np.column_stack(cols)


def first_stage(log: FlightLog) -> tuple[FlightLog, np.ndarray]:
    """The log with its commands replaced by u_hat (eq. I1), and the R^2 per axis."""
    ch = reference_channels(log)
    u_hat = np.zeros_like(log.mu_ref)
    for i in range(4):
        Z = reference_bank(log, i, ch)
        u_hat[:, i] = Z @ np.linalg.lstsq(Z, log.mu_ref[:, i], rcond=None)[0]
    var = np.var(log.mu_ref, axis=0)
    r2 = 1.0 - np.var(log.mu_ref - u_hat, axis=0) / np.where(var > 0, var, np.nan)
    projected = dataclasses.replace(log, mu_ref=u_hat, pre_t=np.zeros(0),
                                    pre_mu_ref=np.zeros((0, 4)))
    return projected, np.nan_to_num(r2)


def _filtered(log, axis, lam, y):
    return np.column_stack([filtered_derivative(log.t, y, lam), filter_foh(log.t, y, lam)])


def iv_estimate(logs, hats, axis: int, lam: float, tau: float, theta0,
                covariance: bool = False):
    """(m, c) by eqs. I2-I3, pooled over the logs (``hats``: their first-stage logs).

    With ``covariance``, also the IV sandwich covariance (Z'Phi)^-1 S (Phi'Z)^-1, S the
    Newey-West long-run covariance of z_t r_t (r the equation residual).
    """
    m, c = theta0
    Phi = np.vstack([_filtered(g, axis, lam, g.mu[:, axis]) for g in logs])
    Om = np.concatenate([filter_zoh(g.t, g.mu_ref[:, axis], lam, delay=tau) for g in logs])
    Z = None
    for _ in range(IV_ITERATIONS):
        if not (m > 0 and c > 0):
            break
        Z = np.vstack([_filtered(g, axis, lam, simulate_axis(h, axis, m, c, tau))
                       for g, h in zip(logs, hats)])
        try:
            m, c = np.linalg.solve(Z.T @ Phi, Z.T @ Om)                    # eq. I3
        except np.linalg.LinAlgError:
            break
    theta = np.array([m, c])
    if not covariance:
        return theta
    if Z is None:
        return theta, np.full((2, 2), np.nan)
    r = Om - Phi @ theta
    # newey_west_covariance(J=Z) gives (Z'Z)^-1 S (Z'Z)^-1; undo the bread, apply IV's
    ZZ = Z.T @ Z
    S = ZZ @ newey_west_covariance(Z, r, segments=[g.n for g in logs]) @ ZZ
    A = np.linalg.pinv(Z.T @ Phi)
    return theta, A @ S @ A.T


def _hat_residuals(logs, hats, axis, m, c, tau):
    if m <= 0 or c <= 0:
        return np.concatenate([np.full(g.n, 1e3) for g in logs])
    return np.concatenate([simulate_axis(h, axis, m, c, tau) - g.mu[:, axis]
                           for g, h in zip(logs, hats)])                   # eq. I4


def fit_axis(logs, hats, axis: int, lam: float, grid, theta_ls_of, delay=None,
             refine: bool = True, delay_max_s: float = 2.0) -> dict:
    """Delay search (eq. I4), IV estimate and refinement for one axis.

    ``theta_ls_of(tau)`` gives the least-squares (m, c) that starts the IV iteration.
    Returns m, c, tau, the least-squares result (``jac``, ``fun``) of the refinement or None.
    """
    if delay is None:
        best = None
        for tau in grid:
            th = iv_estimate(logs, hats, axis, lam, float(tau), theta_ls_of(float(tau)))
            err = np.sum(_hat_residuals(logs, hats, axis, *th, float(tau)) ** 2)
            if best is None or err < best[0]:
                best = (err, float(tau), th)
        _, tau, theta = best
    else:
        tau = float(delay)
        theta = iv_estimate(logs, hats, axis, lam, tau, theta_ls_of(tau))
    iv = theta.copy()
    res = None
    if refine:
        if not (theta[0] > 0 and theta[1] > 0):
            theta = np.abs(theta) + 1e-3
        free = delay is None
        x0 = list(theta) + ([tau] if free else [])
        lo = [1e-6, 1e-6] + ([0.0] if free else [])
        hi = [np.inf, np.inf] + ([delay_max_s] if free else [])
        fun = (lambda p: _hat_residuals(logs, hats, axis, *p)) if free \
            else (lambda p: _hat_residuals(logs, hats, axis, p[0], p[1], tau))
        res = least_squares(fun, np.clip(x0, lo, np.minimum(hi, 1e6)), bounds=(lo, hi),
                            x_scale="jac", diff_step=1e-4)
        theta = res.x[:2]
        if free:
            tau = float(res.x[2])
    return {"m": float(theta[0]), "c": float(theta[1]), "tau": tau, "iv": iv.tolist(),
            "result": res}
