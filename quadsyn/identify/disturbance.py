"""A stochastic disturbance at the model's input, identified from the training logs' equation error.

Per axis the model reads m mu_dot + c mu = mu_ref(t - tau) + d(t), with d a first-order
Gauss-Markov process (correlation time T_c, stationary standard deviation sigma)::

    d_dot = -d / T_c + w,   E[d(t) d(t + s)] = sigma^2 e^{-|s| / T_c}          (eq. D1)

The input-equivalent disturbance is recovered by inverting the axis' exact zero-order-hold
step on each sample interval h_k (a = e^{-c h / m}, b = (1 - a) / c)::

    d_k = (mu[k+1] - a mu[k]) / b - mu_ref(t_k - tau)                          (eq. D2)

White measurement noise on mu adds an MA(1) term to d_k, which leaves its autocovariance at lags
of two samples and more untouched, so eq. D1 is fitted there: rho = gamma(3) / gamma(2) per
sample, T_c = -h / ln rho, sigma^2 = gamma(2) / rho^2 (h the median step). A second_order model
is treated through its stated first-order reduction.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from ..logs.flightlog import FlightLog
from ..models.velocity import AXES, VelocityModel
from .filters import delayed_hold

PAIRS = ((0, 8), (2, 10), (4, 12), (7, 17))
LAG_SPAN_S = 3.0


def equation_error(model: VelocityModel, log: FlightLog, axis: int) -> np.ndarray:
    """d_k of eq. D2 for one axis, shape (N-1,)."""
    model = model.first_order()
    m, c = model.params[PAIRS[axis][0]], model.params[PAIRS[axis][1]]
    h = np.diff(log.t)
    a = np.exp(-c * h / m)
    b = -np.expm1(-c * h / m) / c
    mu = log.mu[:, axis]
    u = delayed_hold(log.t, log.mu_ref[:, axis], float(model.delay_s[axis]))
    return (mu[1:] - a * mu[:-1]) / b - u[:-1]                      # eq. D2


def _autocov(x: np.ndarray, lags) -> np.ndarray:
    x = x - x.mean()
    n = x.shape[0]
    return np.array([np.dot(x[:n - k], x[k:]) / n for k in lags])


def gauss_markov(model: VelocityModel, logs: list[FlightLog]) -> dict:
    """The ``disturbance:`` block of model.yaml: sigma and T_c per axis (eq. D1)."""
    h = float(np.median(np.concatenate([np.diff(log.t) for log in logs])))
    K = max(4, int(round(LAG_SPAN_S / h)))
    lags = np.arange(K + 1)
    axes = {}
    for i, a in enumerate(AXES):
        gam, n = np.zeros(K + 1), 0
        for log in logs:
            d = equation_error(model, log, i)
            gam += d.shape[0] * _autocov(d, lags)
            n += d.shape[0]
        gam /= n
        fit = _fit_exponential(lags[2:], gam[2:])
        if fit is not None:                       # refit over about two correlation times
            k2 = int(np.clip(round(-2.0 / np.log(fit[1])), 4, K))
            fit = _fit_exponential(lags[2:k2 + 1], gam[2:k2 + 1])
        if fit is None:
            axes[a] = {"sigma": float(np.sqrt(max(gam[0], 0.0))), "tau_c_s": None,
                       "note": "no correlation beyond one sample: white at the sample rate"}
            continue
        sigma, rho = fit
        axes[a] = {"sigma": float(sigma), "tau_c_s": float(-h / np.log(rho)),
                   "white_fraction": float(max(0.0, 1.0 - sigma ** 2 / gam[0]))
                   if gam[0] > 0 else None}
    return {"method": "first-order Gauss-Markov at the model input, fitted to the "
                      "autocovariance (lags of 2 samples and more) of the equation error",
            "sample_step_s": h, "axes": axes}


def _fit_exponential(lags: np.ndarray, gam: np.ndarray):
    """(sigma, rho) of gamma(k) = sigma^2 rho^k by least squares, or None if not decaying."""
    if gam[0] <= 0:
        return None
    span = lags[-1] - lags[0]
    rho0 = float(np.clip((max(gam[-1], 1e-3 * gam[0]) / gam[0]) ** (1.0 / span), 0.01, 0.999))
    x0 = [np.log(gam[0] / rho0 ** lags[0]), np.log(-np.log(rho0))]
    scale = gam[0]

    def res(th):
        return (np.exp(th[0] - np.exp(th[1]) * lags) - gam) / scale

    th = least_squares(res, x0).x
    rho = float(np.exp(-np.exp(th[1])))
    if not np.exp(-0.5) < rho < 1.0:             # T_c under two samples: white at this rate
        return None
    return float(np.exp(0.5 * th[0])), rho
