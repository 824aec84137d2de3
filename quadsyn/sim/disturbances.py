"""Seeded random processes that perturb a closed-loop run, sampled on the integration grid.

Every process is a linear shaping filter driven by unit-intensity white noise and discretized
exactly for the step ``dt`` (Van Loan): the state covariance is the stationary one from the
first sample on, so a short run has the statistics the process claims.

- :func:`gauss_markov` — first-order Gauss–Markov, the disturbance model that identification
  writes to model.yaml (``sigma``, correlation time ``tau``): autocorrelation σ² e^{-|τ'|/τ}.
- :func:`dryden` — the Dryden turbulence model of MIL-F-8785C (low altitude), gusts along and
  across the mean wind: H_u(s) = σ_u √(2L_u/V) / (1 + (L_u/V) s),
  H_v(s) = σ_v √(L_v/V) (1 + √3 (L_v/V) s) / (1 + (L_v/V) s)², the same form for w.
  Scaled for unit-intensity white noise, so the output variance is σ² (the spec's π is in its
  one-sided spectrum convention).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov


def discretize_noise(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretization of dx = A x dt + B dW: (Ad, Qd) with x+ = Ad x + w, w ~ N(0, Qd)."""
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = B @ B.T
    M[n:, n:] = A.T
    E = expm(M * dt)                                  # Van Loan (1978)
    Ad = E[n:, n:].T
    Qd = Ad @ E[:n, n:]
    return Ad, 0.5 * (Qd + Qd.T)


def simulate_filter(A, B, C, n: int, dt: float, rng: np.random.Generator) -> np.ndarray:
    """``n`` samples of y = C x of the filter (A, B) driven by unit white noise, stationary."""
    A, B, C = (np.atleast_2d(np.asarray(m, float)) for m in (A, B, C))
    Ad, Qd = discretize_noise(A, B, dt)
    P = solve_continuous_lyapunov(A, -B @ B.T)        # A P + P A' + B B' = 0 (stationary)
    Lq = np.linalg.cholesky(Qd + 1e-300 * np.eye(len(Qd)))
    Lp = np.linalg.cholesky(0.5 * (P + P.T))
    X = np.empty((n, A.shape[0]))
    X[0] = Lp @ rng.standard_normal(A.shape[0])
    W = rng.standard_normal((n - 1, A.shape[0])) @ Lq.T
    for k in range(n - 1):
        X[k + 1] = Ad @ X[k] + W[k]                   # x+ = Ad x + w, w ~ N(0, Qd)
    return X @ C.T


def gauss_markov(n: int, dt: float, sigma, tau, rng: np.random.Generator) -> np.ndarray:
    """(n, m) samples of independent first-order Gauss–Markov processes, one per column.

    d = σ √(2/τ) / (s + 1/τ) white noise: x+ = a x + σ √(1 - a²) w, a = e^{-dt/τ} (exact).
    """
    from scipy.signal import lfilter  # here: scipy.signal costs ~1 s to import
    sigma, tau = np.atleast_1d(np.asarray(sigma, float)), np.atleast_1d(np.asarray(tau, float))
    sigma, tau = np.broadcast_arrays(sigma, tau)
    a = np.exp(-dt / tau)
    w = rng.standard_normal((n, sigma.shape[0])) * (sigma * np.sqrt(1.0 - a * a))
    w[0] = sigma * rng.standard_normal(sigma.shape[0])        # the stationary first sample
    out = np.empty_like(w)
    for j in range(sigma.shape[0]):                            # x+ = a x + sigma sqrt(1-a^2) w
        out[:, j] = lfilter([1.0], [1.0, -a[j]], w[:, j])
    return out


def dryden_filters(airspeed: float, sigma, length) -> list[tuple]:
    """State-space (A, B, C) of the three Dryden gust filters (along, across, vertical)."""
    V = max(float(airspeed), 1e-3)
    out = []
    for i, (s, L) in enumerate(zip(np.broadcast_to(sigma, 3), np.broadcast_to(length, 3))):
        T = L / V
        if i == 0:                                    # sigma sqrt(2L/V) / (1 + T s)
            out.append((np.array([[-1.0 / T]]), np.array([[s * np.sqrt(2 * L / V) / T]]),
                        np.array([[1.0]])))
        else:                                         # sigma sqrt(L/V) (1 + sqrt3 T s)/(1 + T s)^2
            k = s * np.sqrt(L / V) / T ** 2
            A = np.array([[0.0, 1.0], [-1.0 / T ** 2, -2.0 / T]])
            out.append((A, np.array([[0.0], [1.0]]), np.array([[k, k * np.sqrt(3.0) * T]])))
    return out


def dryden(n: int, dt: float, airspeed: float, sigma, length, rng: np.random.Generator,
           heading: float = 0.0) -> np.ndarray:
    """(n, 3) world-frame gust velocities; the along-wind axis points along ``heading`` [rad]."""
    g = np.column_stack([simulate_filter(A, B, C, n, dt, rng)[:, 0]
                         for A, B, C in dryden_filters(airspeed, sigma, length)])
    c, s = np.cos(heading), np.sin(heading)
    return np.column_stack([c * g[:, 0] - s * g[:, 1], s * g[:, 0] + c * g[:, 1], g[:, 2]])


def low_altitude_scales(height_m: float, w20_mps: float) -> tuple[np.ndarray, np.ndarray]:
    """MIL-F-8785C low-altitude turbulence intensities and scale lengths at height h [m].

    L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 (h in ft), σ_w = 0.1 W20,
    σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4 (h in ft), W20 the wind speed at 20 ft.
    """
    h = max(float(height_m), 1.0) / 0.3048            # the formulas are in feet
    d = 0.177 + 0.000823 * h
    L = np.array([h / d ** 1.2, h / d ** 1.2, h]) * 0.3048
    sw = 0.1 * w20_mps
    return np.array([sw / d ** 0.4, sw / d ** 0.4, sw]), L
