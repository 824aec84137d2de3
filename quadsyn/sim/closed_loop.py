"""Closed-loop simulation: a plant integrated by RK4, a controller sampled with zero-order hold.

The plant's per-input delay is honoured exactly: an integration step is split wherever a delayed
command starts to apply, so every RK4 piece sees a constant input.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .result import SimResult
from .rk4 import DelayedHold, rk4_step


def simulate(plant, controller, reference, x0, duration_s: float, dt: float = 0.01,
             u_before=None) -> SimResult:
    """Fly ``controller`` on ``plant`` along ``reference`` for ``duration_s`` seconds.

    Parameters
    ----------
    plant
        An object with ``f(x, u)``, ``delay_s``, ``state_names``, ``input_names``, ``pose(X)``
        and optional bounds ``u_min``, ``u_max``, ``x_min``, ``x_max``.
    controller
        Called as ``u = controller(t, x, ref)`` every ``controller.period`` seconds (rounded to
        a whole number of integration steps); ``controller.diagnostics`` is recorded per call.
    reference
        An object with ``eval(t) -> (p, dp, ddp)``.
    x0 : array_like
        Initial state.
    duration_s, dt : float
        Length of the run and the integration step [s].
    u_before : array_like, optional
        The input applied before the first command arrives through the delay (default: the
        plant's ``u_hover`` if it has one, else zeros).

    Returns
    -------
    SimResult
    """
    n_steps = int(round(duration_s / dt))
    every = max(1, int(round(controller.period / dt)))
    x = np.asarray(x0, float).copy()
    nx, nu = x.shape[0], len(plant.input_names)
    delay = np.asarray(getattr(plant, "delay_s", np.zeros(nu)), float)
    if u_before is None:
        u_before = getattr(plant, "u_hover", np.zeros(nu))
    n_ctrl = math.ceil(n_steps / every)
    cmd_t, cmd_u = np.empty(n_ctrl), np.empty((n_ctrl, nu))
    X = np.empty((n_steps + 1, nx))
    U = np.empty((n_steps + 1, nu))
    X[0] = x
    step_time = np.empty(n_ctrl)
    diags: list[dict] = []
    controller.reset()
    f = plant.f
    any_delay = bool(np.any(delay > 0))
    k_ctrl = 0
    for k in range(n_steps):
        t = k * dt
        if k % every == 0:
            tic = time.perf_counter()
            u = np.asarray(controller(t, x, reference), float)
            step_time[k_ctrl] = time.perf_counter() - tic
            diags.append(dict(controller.diagnostics))
            cmd_t[k_ctrl], cmd_u[k_ctrl] = t, u
            k_ctrl += 1
            hold = DelayedHold(cmd_t[:k_ctrl], cmd_u[:k_ctrl], delay, before=u_before) \
                if any_delay else None
        U[k] = u
        if hold is None:
            x = rk4_step(f, x, u, dt)
        else:
            for a, b, ua in hold.pieces(t, t + dt):
                x = rk4_step(f, x, ua, b - a)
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
                     step_time_s=step_time[:k_ctrl], diagnostics=diags)
