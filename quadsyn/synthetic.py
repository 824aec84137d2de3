"""Synthetic flight logs from the project's own simulator, for tests, benchmarks and data/.

:func:`synthetic_flight` flies open loop: random-amplitude square-wave commands (like the M100
identification flights) on an irregular, jittered sample grid, integrated exactly through the
delayed hold, with optional white measurement noise. :func:`closed_loop_flight` flies a tracking
controller against an input disturbance (a closed-loop log that carries its desired trajectory).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .logs.flightlog import FlightLog, make_flight_log
from .models.velocity import C_INDEX, M_INDEX, VelocityModel, diagonal_params
from .sim.rk4 import simulate_open_loop

# a plausible M100-like parameter set (close to what the real Test2 flight identifies)
TRUE_PARAMS = diagonal_params([0.24, 0.23, 0.34, 0.19], [0.90, 0.94, 0.94, 1.05])
TRUE_DELAY = np.array([0.20, 0.22, 0.15, 0.09])


def square_wave_commands(t: np.ndarray, rng: np.random.Generator, amplitude=(0.7, 0.7, 0.5, 1.0),
                         hold_s=(2.0, 5.0)) -> np.ndarray:
    """Per axis: a level drawn uniformly in [-A, A] held for a random 2-5 s, then the next."""
    out = np.zeros((t.shape[0], 4))
    for i, amp in enumerate(amplitude):
        switch = 0.0
        level = 0.0
        for k, tk in enumerate(t):
            if tk >= switch:
                level = rng.uniform(-amp, amp)
                switch = tk + rng.uniform(*hold_s)
            out[k, i] = level
    return out


def synthetic_flight(duration_s: float = 60.0, rate_hz: float = 30.0, *, seed: int = 0,
                     model: VelocityModel | None = None, jitter: float = 0.0,
                     noise: tuple[float, float] = (0.0, 0.0),
                     input_disturbance: tuple | None = None, delay_s=None) -> dict:
    """Fly ``model`` (default: TRUE_PARAMS, TRUE_DELAY) open loop and return its signals.

    Parameters
    ----------
    jitter : float
        Relative sample-time jitter: each step is (1 + jitter * U(-1, 1)) / rate_hz.
    noise : (float, float)
        Standard deviation of white noise on the measured body velocities (linear, yaw rate).
    input_disturbance : (sigma, tau_c_s), optional
        A first-order Gauss-Markov process per axis added to the commands the vehicle obeys
        (not to the logged ones): stationary standard deviation ``sigma`` (scalar or 4 values)
        and correlation time ``tau_c_s``, sampled exactly on the log's grid.
    delay_s : array_like, optional
        Input delays that replace the model's.

    Returns
    -------
    dict with t (N,), eta (N, 4), mu (N, 4) (noisy), mu_ref (N, 4), v_world (N, 4), model.
    """
    rng = np.random.default_rng(seed)
    model = model or VelocityModel(TRUE_PARAMS, TRUE_DELAY)
    if delay_s is not None:
        model = VelocityModel(model.params, np.asarray(delay_s, float), model.dx, model.dy,
                              structure=model.structure, j2=model.j2)
    n = int(duration_s * rate_hz)
    steps = (1.0 + jitter * rng.uniform(-1, 1, n - 1)) / rate_hz
    t = np.concatenate([[0.0], np.cumsum(steps)])
    mu_ref = square_wave_commands(t, rng)
    applied = mu_ref
    if input_disturbance is not None:
        applied = mu_ref + gauss_markov_samples(t, *input_disturbance, rng=rng)
    x0 = np.array([0.0, 0.0, 5.0, 0.3, 0.0, 0.0, 0.0, 0.0])
    if model.j2 is not None:
        x0 = np.concatenate([x0, np.zeros(4)])
    X = simulate_open_loop(model.f, x0, t, applied, model.delay_s, substeps=2)
    eta, mu = X[:, :4], X[:, 4:8].copy()
    mu[:, :3] += noise[0] * rng.standard_normal((n, 3))
    mu[:, 3] += noise[1] * rng.standard_normal(n)
    c, s = np.cos(eta[:, 3]), np.sin(eta[:, 3])
    v_world = np.column_stack([c * mu[:, 0] - s * mu[:, 1], s * mu[:, 0] + c * mu[:, 1],
                               mu[:, 2], mu[:, 3]])
    return {"t": t, "eta": eta, "mu": mu, "mu_ref": mu_ref, "v_world": v_world, "model": model}


def gauss_markov_samples(t: np.ndarray, sigma, tau_c_s: float,
                         rng: np.random.Generator) -> np.ndarray:
    """Exact samples of d_dot = -d/T_c + w (stationary std sigma) on the grid t, shape (N, 4)."""
    sigma = np.broadcast_to(np.asarray(sigma, float), (4,))
    a = np.exp(-np.diff(t) / tau_c_s)
    d = np.zeros((t.shape[0], 4))
    d[0] = sigma * rng.standard_normal(4)
    w = rng.standard_normal((t.shape[0] - 1, 4))
    for k in range(t.shape[0] - 1):
        d[k + 1] = a[k] * d[k] + sigma * np.sqrt(1.0 - a[k] ** 2) * w[k]
    return d


def synthetic_log(source: str = "synthetic", **kwargs) -> FlightLog:
    """:func:`synthetic_flight` as a :class:`FlightLog`."""
    d = synthetic_flight(**kwargs)
    return make_flight_log(source, d["t"], d["eta"], d["mu_ref"], mu=d["mu"])


def to_csv_frame(d: dict) -> pd.DataFrame:
    """Canonical CSV columns with world-frame velocities (as most autopilots log them)."""
    cols = {"t": d["t"]}
    for i, c in enumerate(("x", "y", "z", "psi")):
        cols[c] = d["eta"][:, i]
    for i, c in enumerate(("vx", "vy", "vz", "psi_rate")):
        cols[c] = d["v_world"][:, i]
    for i, c in enumerate(("u_l_ref", "u_m_ref", "u_n_ref", "omega_ref")):
        cols[c] = d["mu_ref"][:, i]
    return pd.DataFrame(cols)


def closed_loop_flight(duration_s: float = 60.0, rate_hz: float = 30.0, *, seed: int = 0,
                       gain=(1.5, 1.5, 1.5, 1.5), input_disturbance=(0.3, 1.0),
                       noise: tuple[float, float] = (0.0, 0.0), substeps: int = 10) -> dict:
    """Fly the decoupled TRUE model under a kinematic tracking controller (a closed-loop log).

    Desired trajectory h_d(t) (x_d, y_d, z_d, psi_d): per axis a multisine of six frequencies
    log-spaced over 0.2-4 rad/s, random phases, each sine with a velocity amplitude of
    0.25 m/s (0.3 rad/s on yaw), so the loop is excited over the model's bandwidth. Controller,
    at every sample t_k from the measured pose, world frame then rotated into the body with
    the measured yaw::

        v_w = h_d_dot(t_k) + K (h_d(t_k) - h(t_k)),   mu_ref = (Rz(psi)' v_w[:2], v_w[2], v_w[3])

    The vehicle obeys mu_ref(t - tau) + d(t), with d a Gauss-Markov input disturbance
    (sigma, tau_c_s) that the loop reacts to: the logged commands are correlated with it, which
    is what biases least squares on closed-loop data. Each axis m mu_dot + c mu = u is
    integrated exactly on a grid ``substeps`` times finer than the log (delays rounded to it,
    inputs held on it), the pose by the trapezoidal rule on that grid.

    Returns
    -------
    dict with t, eta, mu (noisy), mu_ref, desired (N, 4), model (delays as rounded).
    """
    rng = np.random.default_rng(seed)
    h = 1.0 / (rate_hz * substeps)
    n = int(duration_s * rate_hz)
    nf = (n - 1) * substeps + 1
    tf = np.arange(nf) * h
    delay_steps = np.round(TRUE_DELAY / h).astype(int)
    model = VelocityModel(TRUE_PARAMS, delay_steps * h)
    m = TRUE_PARAMS[M_INDEX]
    c = TRUE_PARAMS[C_INDEX]
    w = np.tile(np.geomspace(0.2, 4.0, 6), (4, 1)) * rng.uniform(0.9, 1.1, (4, 6))
    amp = np.array([[0.25], [0.25], [0.25], [0.3]]) / w          # position amplitude
    phase = rng.uniform(0, 2 * np.pi, (4, 6))
    offset = np.array([0.0, 0.0, 5.0, 0.0])
    hd = lambda s: offset + np.sum(amp * np.sin(w * s + phase), axis=1)           # noqa: E731
    hd_dot = lambda s: np.sum(amp * w * np.cos(w * s + phase), axis=1)             # noqa: E731
    d = gauss_markov_samples(tf, *input_disturbance, rng=rng)
    K = np.asarray(gain, float)
    eta = hd(0.0).copy()
    mu = np.zeros(4)
    cmds = np.zeros((n, 4))
    log_eta, log_mu, des = np.zeros((n, 4)), np.zeros((n, 4)), np.zeros((n, 4))
    a = np.exp(-c / m * h)                                       # exact step of each axis
    for j in range(nf):
        k, r = divmod(j, substeps)
        if r == 0:
            log_eta[k], log_mu[k], des[k] = eta, mu, hd(tf[j])
            v = hd_dot(tf[j]) + K * (des[k] - eta)
            cs, sn = np.cos(eta[3]), np.sin(eta[3])
            cmds[k] = [cs * v[0] + sn * v[1], -sn * v[0] + cs * v[1], v[2], v[3]]
        if j == nf - 1:
            break
        src = np.maximum(j - delay_steps, 0) // substeps          # command sent by t - tau
        u = cmds[src, [0, 1, 2, 3]] + d[j]
        mu_new = a * mu + (1.0 - a) * u / c                      # m mu' + c mu = u, exact
        cs0, sn0 = np.cos(eta[3]), np.sin(eta[3])
        psi1 = eta[3] + 0.5 * h * (mu[3] + mu_new[3])
        cs1, sn1 = np.cos(psi1), np.sin(psi1)
        vx = 0.5 * (cs0 * mu[0] - sn0 * mu[1] + cs1 * mu_new[0] - sn1 * mu_new[1])
        vy = 0.5 * (sn0 * mu[0] + cs0 * mu[1] + sn1 * mu_new[0] + cs1 * mu_new[1])
        eta = eta + h * np.array([vx, vy, 0.5 * (mu[2] + mu_new[2]), 0.5 * (mu[3] + mu_new[3])])
        mu = mu_new
    t = tf[::substeps]
    log_mu[:, :3] += noise[0] * rng.standard_normal((n, 3))
    log_mu[:, 3] += noise[1] * rng.standard_normal(n)
    return {"t": t, "eta": log_eta, "mu": log_mu, "mu_ref": cmds, "desired": des,
            "model": model}


def closed_loop_log(source: str = "synthetic-closed-loop", **kwargs) -> FlightLog:
    """:func:`closed_loop_flight` as a :class:`FlightLog` carrying its desired trajectory."""
    d = closed_loop_flight(**kwargs)
    return make_flight_log(source, d["t"], d["eta"], d["mu_ref"], mu=d["mu"],
                           desired=d["desired"])
