"""Free-run simulation of the velocity model from recorded commands, and fit metrics."""

from __future__ import annotations

import numpy as np

from ..logs.flightlog import FlightLog
from ..models.velocity import AXES, VelocityModel
from ..sim.rk4 import simulate_open_loop
from .filters import filter_zoh


def simulate_axis(log: FlightLog, axis: int, m: float, c: float, tau: float) -> np.ndarray:
    """One decoupled axis, m mu_dot + c mu = mu_ref(t - tau), exactly, from the measured mu(0).

    As a first-order lag: mu_dot = (c/m) (mu_ref(t - tau)/c - mu).
    """
    return filter_zoh(log.t, log.mu_ref[:, axis] / c, c / m, y0=log.mu[0, axis], delay=tau,
                      history=(log.pre_t, log.pre_mu_ref[:, axis] / c))


def free_run(model: VelocityModel, log: FlightLog) -> np.ndarray:
    """The model's body velocities driven by the log's commands alone, shape (N, 4)."""
    p = model.params
    if model.j2 is not None and model.dx == 0 and model.dy == 0:
        from .second_order import simulate_axis2
        pairs = ((0, 8), (2, 10), (4, 12), (7, 17))
        return np.column_stack([simulate_axis2(log, i, model.j2[i], p[a], p[b],
                                               model.delay_s[i])
                                for i, (a, b) in enumerate(pairs)])
    if model.j2 is not None:
        x0 = np.concatenate([log.mu[0], np.zeros(4)])
        f = lambda x, u: model.f(np.concatenate([np.zeros(4), x]), u)[4:]  # noqa: E731
        return simulate_open_loop(f, x0, log.t, log.mu_ref, model.delay_s, substeps=2,
                                  history=(log.pre_t, log.pre_mu_ref))[:, :4]
    if model.dx == 0 and model.dy == 0:
        pairs = ((0, 8), (2, 10), (4, 12), (7, 17))
        return np.column_stack([simulate_axis(log, i, p[a], p[b], model.delay_s[i])
                                for i, (a, b) in enumerate(pairs)])
    # coupled through the offsets: integrate mu_dot = M^-1 (mu_ref - C mu) by RK4, split at
    # every delayed command switch, on the log's grid (sub-stepped where the grid is coarse)
    return simulate_open_loop(model.mu_f, log.mu[0], log.t, log.mu_ref, model.delay_s,
                              substeps=2, history=(log.pre_t, log.pre_mu_ref))


def fit_metrics(measured: np.ndarray, simulated: np.ndarray) -> dict:
    """RMSE and fit % = 100 (1 - |y - y_hat| / |y - mean(y)|) per axis."""
    err = measured - simulated
    rmse = np.sqrt(np.mean(err ** 2, axis=0))
    spread = np.linalg.norm(measured - measured.mean(axis=0), axis=0)
    fit = 100.0 * (1.0 - np.linalg.norm(err, axis=0) / np.where(spread > 0, spread, np.nan))
    return {"rmse": {a: float(v) for a, v in zip(AXES, rmse)},
            "fit_percent": {a: (float(v) if np.isfinite(v) else None) for a, v in zip(AXES, fit)}}


def pooled_metrics(model: VelocityModel, logs: list[FlightLog]) -> tuple[dict, list[np.ndarray]]:
    """Metrics over several logs pooled (samples concatenated), plus each log's own."""
    sims = [free_run(model, log) for log in logs]
    out = fit_metrics(np.vstack([log.mu for log in logs]), np.vstack(sims))
    out["logs"] = {log.source: fit_metrics(log.mu, s) for log, s in zip(logs, sims)}
    return out, sims
