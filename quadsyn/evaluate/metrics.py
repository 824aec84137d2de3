"""Closed-loop metrics of one run: the stable keys of ``validate/metrics.json`` (DESIGN.md).

Errors are reference minus actual pose on the integration grid (yaw wrapped); constraint
violations are counted at the control instants against what the controller's family states
(:attr:`quadsyn.controllers.base.Family.constraints`) and the plant's own bounds; solver failures
are the steps whose diagnostics ``status`` is a failure
(:func:`quadsyn.controllers.base.is_failure`).
"""

from __future__ import annotations

import numpy as np

from ..controllers.base import REGISTRY, Constraints, is_failure
from . import windows

AXES = ("x", "y", "z", "psi")
TOL = 1e-6


def settling_time(t: np.ndarray, err_norm: np.ndarray) -> float | None:
    """Time after which ``err_norm`` stays below 5 % of its initial value (never below the band
    floor of :data:`quadsyn.evaluate.windows.SETTLE_FLOOR`); None if it is outside at the end."""
    if not np.isfinite(err_norm[0]):
        return None
    ts = windows.settling_time(t, err_norm, err_norm[0])
    return None if ts is None else float(t[0] + ts)


def _bounds(constraints: Constraints, plant):
    """Input bounds of the controller (its stated constraints) and the plant, combined."""
    n = len(plant.input_names)
    lo = [np.asarray(b, float) for b in (constraints.u_min, getattr(plant, "u_min", None))
          if b is not None and np.ndim(b) == 1]
    hi = [np.asarray(b, float) for b in (constraints.u_max, getattr(plant, "u_max", None))
          if b is not None and np.ndim(b) == 1]
    lo = [b for b in lo if b.shape == (n,)]
    hi = [b for b in hi if b.shape == (n,)]
    return (np.max(lo, axis=0) if lo else None), (np.min(hi, axis=0) if hi else None)


def stated_constraints(artifact: dict) -> Constraints:
    """The constraints the artifact's family states (its ``constraints`` of the contract)."""
    return REGISTRY[artifact["type"]].constraints(artifact)


def constraint_violations(result, constraints: Constraints, plant) -> int:
    """Control steps at which an input or state bound was exceeded by more than 1e-6.

    The bounds are the controller's ``constraints`` (input bounds, the change of its command
    between control steps, bounds on named plant states) and the plant's own (``u_min``,
    ``u_max``, ``x_min``, ``x_max``); states are taken at the control instants.
    """
    U = result.control_u
    idx = np.searchsorted(result.t, result.control_t - 1e-9)
    X = result.X[np.minimum(idx, len(result.t) - 1)]
    bad = np.zeros(U.shape[0], bool)
    lo, hi = _bounds(constraints, plant)
    if lo is not None:
        bad |= np.any(U < lo - TOL, axis=1)
    if hi is not None:
        bad |= np.any(U > hi + TOL, axis=1)
    for name in ("x_min", "x_max"):
        b = getattr(plant, name, None)
        if b is not None:
            b = np.asarray(b, float)
            bad |= np.any(X < b - TOL, axis=1) if name == "x_min" else np.any(X > b + TOL, axis=1)
    for name, (lo_b, hi_b) in constraints.state_bounds.items():
        if name in result.state_names:
            col = X[:, result.state_names.index(name)]
            bad |= (col < lo_b - TOL) | (col > hi_b + TOL)
    if constraints.du_max is not None and U.shape[0] > 1:
        du = np.asarray(constraints.du_max, float)
        bad[1:] |= np.any(np.abs(np.diff(U, axis=0)) > du + TOL, axis=1)
    return int(bad.sum())


def _stats_ms(seconds: np.ndarray) -> dict:
    ms = np.asarray(seconds) * 1e3
    if ms.size == 0:
        return {"mean": None, "median": None, "p95": None, "max": None, "quantiles": []}
    return {"mean": float(ms.mean()), "median": float(np.median(ms)),
            "p95": float(np.percentile(ms, 95)), "max": float(ms.max()),
            # the distribution for the report's CDF: every 2.5 % from the minimum to the maximum
            "quantiles": [float(v) for v in np.percentile(ms, np.linspace(0, 100, 41))]}


def diagnostics_summary(diags: list[dict]) -> dict:
    """Counts of boolean diagnostics (active constraints, fallbacks) and of each ``status``
    value, means and maxima of numeric ones."""
    out = {}
    keys = sorted({k for d in diags for k in d})
    for k in keys:
        vals = [d[k] for d in diags if k in d]
        if k == "status":
            for v in sorted({str(v) for v in vals}):
                out[f"status_{v}_steps"] = sum(1 for x in vals if str(x) == v)
            continue
        if all(isinstance(v, (bool, np.bool_)) for v in vals):
            out[f"{k}_steps"] = int(sum(bool(v) for v in vals))
        elif all(isinstance(v, (int, float, np.integer, np.floating)) for v in vals) and vals:
            arr = np.asarray(vals, float)
            if np.all(np.isfinite(arr)):
                out[f"{k}_mean"] = float(arr.mean())
                out[f"{k}_max"] = float(arr.max())
    out["control_steps"] = len(diags)
    return out


def chattering(control_t, control_u, input_names, tol: float = 1e-6) -> dict:
    """Chattering of each input over a run: reversals of the command's step and its travel.

    With du_k = u_{k+1} - u_k, ``sign_changes_per_s`` counts the k where du_k and du_{k-1}
    have opposite signs (both larger than ``tol`` in magnitude), ``total_variation_per_s`` is
    sum_k |du_k|; both per second of the run (the span of the control times).
    """
    U = np.asarray(control_u, float)
    t = np.asarray(control_t, float)
    names = list(input_names)
    span = float(t[-1] - t[0]) if t.size > 1 else 0.0
    if U.shape[0] < 3 or span <= 0:
        zero = {n: 0.0 for n in names}
        return {"sign_changes_per_s": dict(zero), "total_variation_per_s": dict(zero)}
    du = np.diff(U, axis=0)
    big = np.abs(du) > tol
    flips = (np.sign(du[1:]) * np.sign(du[:-1]) < 0) & big[1:] & big[:-1]
    with np.errstate(invalid="ignore"):
        sc, tv = flips.sum(axis=0) / span, np.abs(du).sum(axis=0) / span
    return {"sign_changes_per_s": {n: float(v) for n, v in zip(names, sc)},
            "total_variation_per_s": {n: float(v) for n, v in zip(names, tv)}}


def run_errors(result, steady_after_s: float) -> tuple[dict, dict]:
    """(the error metrics of a run: ``rmse``, ``max_abs_error``, ``steady_max_abs_error``,
    ``steady_rmse``, ``diverged``; its ``windows`` block): the part of :func:`run_metrics` a
    sweep keeps, computed once here for both."""
    e = result.error
    finite = np.all(np.isfinite(e), axis=1)
    pos = np.linalg.norm(e[:, :3], axis=1)
    win = windows.window_metrics(result, steady_after_s)
    with np.errstate(invalid="ignore"):
        rmse = np.sqrt(np.mean(e ** 2, axis=0))
        out = {
            "rmse": {**{a: float(v) for a, v in zip(AXES, rmse)},
                     "position": float(np.sqrt(np.mean(pos ** 2)))},
            "max_abs_error": {**{a: float(v) for a, v in zip(AXES, np.abs(e).max(axis=0))},
                              "position": float(pos.max())},
            # over the steady window of each reference segment (windows.py): for a moving
            # reference from steady_after_s to the end, for set points each segment's own
            "steady_max_abs_error": win["steady_max_abs_error"],
            "steady_rmse": win["steady_rmse"],
            "diverged": bool(not finite.all()),
        }
    return out, win


def run_metrics(result, artifact: dict, plant, steady_after_s: float) -> dict:
    """All metrics of one scenario x controller run of the controller ``artifact``."""
    errors, win = run_errors(result, steady_after_s)
    failures = sum(1 for d in result.diagnostics if is_failure(d.get("status")))
    with np.errstate(invalid="ignore"):
        out = {
            "rmse": errors["rmse"],
            "max_abs_error": errors["max_abs_error"],
            "steady_max_abs_error": errors["steady_max_abs_error"],
            "steady_rmse": errors["steady_rmse"],
            "step_time_ms": _stats_ms(result.step_time_s),
            "solver_failures": int(failures),
            "constraint_violations": constraint_violations(result, stated_constraints(artifact),
                                                           plant),
            "settling_time_s": win["settling_time_s"],
            "windows": win,
            "control_period_s": windows.control_period(result, artifact),
            "diverged": errors["diverged"],
            # over every integration step, not only at the control instants
            "max_tilt_deg": (float(np.rad2deg(np.abs(result.X[:, [
                result.state_names.index("alpha"), result.state_names.index("beta")]]).max()))
                if "alpha" in result.state_names else None),
            "diagnostics": diagnostics_summary(result.diagnostics),
            "chattering": chattering(result.control_t, result.control_u, result.input_names),
        }
    return out


def extrapolation(control_u, input_names, excitation: dict | None) -> dict:
    """Per velocity axis whose commands leave the range the model was identified on (the
    model file's ``excitation``, widened by :data:`quadsyn.identify.adequacy.
    EXTRAPOLATION_MARGIN` of its larger bound): ``{axis: {flown: [lo, hi], identified:
    [lo, hi]}}``; empty when every command stays inside or nothing is known."""
    from ..identify.adequacy import outside
    U = np.asarray(control_u, float)
    out = {}
    for j, name in enumerate(input_names):
        axis = name.removesuffix("_ref")
        rng = ((excitation or {}).get(axis) or {}).get("command")
        if rng is None or U.shape[0] == 0 or not np.all(np.isfinite(U[:, j])):
            continue
        flown = [float(U[:, j].min()), float(U[:, j].max())]
        if outside(rng, flown):
            out[axis] = {"flown": flown, "identified": [float(rng[0]), float(rng[1])]}
    return out

