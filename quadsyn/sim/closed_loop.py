"""Closed-loop simulation: a plant integrated by RK4, a controller sampled with zero-order hold.

The controller is sampled at its own period exactly and the plant's per-input delay is honoured
exactly: an integration step is split wherever a sample falls or a delayed command starts to
apply, so every RK4 piece sees a constant input. Disturbances enter as inputs held per
integration step (an additive input disturbance, wind for plants that take it), the sensor sits
between what the plant shows (``observe``) and the controller.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from .result import SimResult
from .rk4 import DelayedHold, rk4_step


def sample_times(period: float, duration_s: float, jitter: float = 0.0,
                 rng: np.random.Generator | None = None) -> np.ndarray:
    """The controller's sampling instants j * period in [0, duration_s), optionally jittered.

    ``jitter`` is the relative standard deviation of each interval (truncated to +-3 sigma and
    to [0.1, 1.9] periods so instants stay ordered); the instants are what a real flight
    computer's loop produces, and the controller is told the nominal period.
    """
    n = int(np.floor(duration_s / period - 1e-9)) + 1
    if jitter <= 0:
        return np.arange(n) * period
    steps = period * (1.0 + np.clip(jitter * rng.standard_normal(n - 1), -3 * jitter, 3 * jitter))
    t = np.concatenate([[0.0], np.cumsum(np.clip(steps, 0.1 * period, 1.9 * period))])
    return t[t < duration_s - 1e-12]


def simulate(plant, controller, reference, x0, duration_s: float, dt: float = 0.01,
             u_before=None, *, samples: np.ndarray | None = None,
             input_disturbance: np.ndarray | None = None, wind: np.ndarray | None = None,
             sensor: Callable | None = None) -> SimResult:
    """Fly ``controller`` on ``plant`` along ``reference`` for ``duration_s`` seconds.

    Parameters
    ----------
    plant
        An object with ``f(x, u)`` (``f(x, u, d)`` if it takes ``wind``), ``delay_s``,
        ``state_names``, ``input_names``, ``pose(X)``, optional bounds ``u_min``, ``u_max``,
        ``x_min``, ``x_max``, and optional ``observe(x)``: what the controller sees of the state.
    controller
        Called as ``u = controller(t, y, ref)`` at the instants ``samples`` (default: every
        ``controller.period`` seconds exactly; an integration step is split at an instant that
        falls inside it); ``controller.diagnostics`` is recorded per call.
    reference
        An object with ``eval(t) -> (p, dp, ddp)``.
    x0 : array_like
        Initial state.
    duration_s, dt : float
        Length of the run and the integration step [s].
    u_before : array_like, optional
        The input applied before the first command arrives through the delay (default: the
        plant's ``u_hover`` if it has one, else zeros).
    samples : array_like, optional
        The controller's sampling instants (see :func:`sample_times` for a jittered loop).
    input_disturbance : array_like (n_steps, n_inputs), optional
        Added to the applied input over integration step k (held, like the input).
    wind : array_like (n_steps, n_wind), optional
        Passed to ``plant.f(x, u, wind[k])`` over step k.
    sensor : callable, optional
        ``y = sensor(y)`` between the plant's ``observe`` and the controller (noise, estimator).

    Returns
    -------
    SimResult
    """
    n_steps = int(round(duration_s / dt))
    t_end = n_steps * dt
    if samples is None:
        samples = sample_times(controller.period, t_end)
    samples = np.asarray(samples, float)
    x = np.asarray(x0, float).copy()
    nx, nu = x.shape[0], len(plant.input_names)
    delay = np.asarray(getattr(plant, "delay_s", np.zeros(nu)), float)
    if u_before is None:
        u_before = getattr(plant, "u_hover", np.zeros(nu))
    n_ctrl = samples.shape[0]
    cmd_t, cmd_u = np.empty(n_ctrl), np.empty((n_ctrl, nu))
    seen = np.empty((n_ctrl, 4)) if sensor is not None else None
    X = np.empty((n_steps + 1, nx))
    U = np.empty((n_steps + 1, nu))
    X[0] = x
    step_time = np.empty(n_ctrl)
    diags: list[dict] = []
    controller.reset()
    if hasattr(sensor, "reset"):
        sensor.reset()
    observe = getattr(plant, "observe", None)
    any_delay = bool(np.any(delay > 0))
    hold, u = None, np.asarray(u_before, float)
    k_ctrl = 0
    tol = 1e-9 * dt
    for k in range(n_steps):
        t = k * dt
        f = _step_rhs(plant, k, input_disturbance, wind)
        a = t
        while k_ctrl < n_ctrl and samples[k_ctrl] < t + dt - tol:
            s = samples[k_ctrl]
            if s > a + tol:                               # the instant falls inside the step
                x = _advance(f, x, u, hold, a, s)
                a = s
            ts = t if abs(s - t) <= tol else s
            y = x if observe is None else observe(x)
            if sensor is not None:
                y = sensor(y)
                seen[k_ctrl] = y[:4]          # sensors act on the velocity-level view
            tic = time.perf_counter()
            u = np.asarray(controller(ts, y, reference), float)
            step_time[k_ctrl] = time.perf_counter() - tic
            diags.append(dict(controller.diagnostics))
            cmd_t[k_ctrl], cmd_u[k_ctrl] = ts, u
            k_ctrl += 1
            hold = DelayedHold(cmd_t[:k_ctrl], cmd_u[:k_ctrl], delay, before=u_before) \
                if any_delay else None
        U[k] = u
        x = _advance(f, x, u, hold, a, t + dt)
        if not np.all(np.isfinite(x)):
            X[k + 1:] = np.nan
            U[k + 1:] = np.nan
            break
        X[k + 1] = x
    U[-1] = U[-2] if n_steps else 0.0
    t_grid = np.arange(n_steps + 1) * dt
    p, dp, _ = reference.eval(t_grid)
    return SimResult(t=t_grid, X=X, U=U, ref=p, ref_rate=dp, pose=plant.pose(X),
                     state_names=tuple(plant.state_names), input_names=tuple(plant.input_names),
                     control_t=cmd_t[:k_ctrl], control_u=cmd_u[:k_ctrl],
                     step_time_s=step_time[:k_ctrl], diagnostics=diags,
                     control_pose=None if seen is None else seen[:k_ctrl])


def _step_rhs(plant, k: int, input_disturbance, wind) -> Callable:
    """The right-hand side over integration step k, with that step's disturbances held."""
    if input_disturbance is None and wind is None:
        return plant.f
    d = None if input_disturbance is None else input_disturbance[k]
    w = None if wind is None else wind[k]
    if w is None:
        return lambda x, u: plant.f(x, u + d)
    if d is None:
        return lambda x, u: plant.f(x, u, w)
    return lambda x, u: plant.f(x, u + d, w)


def _advance(f, x, u, hold, a: float, b: float) -> np.ndarray:
    """Integrate from a to b with the held input (split where a delayed command arrives)."""
    if hold is None:
        return rk4_step(f, x, u, b - a)
    for s, e, ua in hold.pieces(a, b):
        x = rk4_step(f, x, ua, e - s)
    return x
