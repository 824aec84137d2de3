"""The errors of an error trace alone: the logged flight's (``compare: flown``) and those of the
pose a controller saw (what a flight log records), over the same windows as a run's metrics."""

from __future__ import annotations

import numpy as np


def logged_metrics(result, steady_after_s: float) -> dict:
    """``logged_rmse`` and ``logged_steady_rmse``: the error of the pose the controller saw at
    its samples (what a flight log records: the estimate, drift and noise included)."""
    t, e = logged_error(result)
    m = error_metrics(t, e, steady_after_s)
    return {"logged_rmse": m["rmse"], "logged_steady_rmse": m["steady_rmse"]}


def logged_error(result) -> tuple[np.ndarray, np.ndarray]:
    """(control instants, reference - seen pose): the error a log records (the true pose's
    error where the run had no sensor)."""
    if result.control_pose is None:
        return result.t, result.error
    ref = np.column_stack([np.interp(result.control_t, result.t, result.ref[:, j])
                           for j in range(4)])                 # the reference at the samples
    e = ref - result.control_pose
    e[:, 3] = np.angle(np.exp(1j * e[:, 3]))
    return result.control_t, e


def error_metrics(t: np.ndarray, e: np.ndarray, steady_after_s: float) -> dict:
    """rmse, steady_rmse, max_abs_error, steady_max_abs_error per axis and position."""
    axes = ("x", "y", "z", "psi")
    pos = np.linalg.norm(e[:, :3], axis=1)
    steady = t >= steady_after_s - 1e-12

    def block(fn, sel):
        return {**{a: float(fn(e[sel, j])) for j, a in enumerate(axes)},
                "position": float(fn(pos[sel]))}

    def rms(v):                        # an empty window (a run that stopped early): nan
        return np.sqrt(np.mean(v ** 2)) if v.size else np.nan

    def mx(v):
        return np.abs(v).max() if v.size else np.nan
    everything = np.ones_like(steady)
    return {"rmse": block(rms, everything), "steady_rmse": block(rms, steady),
            "max_abs_error": block(mx, everything), "steady_max_abs_error": block(mx, steady),
            "duration_s": float(t[-1]) if t.size else 0.0}
