"""Reference trajectories for position and yaw, with analytic or interpolated derivatives.

Every reference answers ``eval(t) -> (p, dp, ddp)``: position/yaw (x, y, z, psi) and its first and
second time derivatives, each of shape (4,) for a scalar ``t`` or (len(t), 4) for an array.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline

from ..checks import check_choice, check_float, check_keys, check_vector
from ..errors import RecipeError

AXES = ("x", "y", "z", "psi")


class Reference:
    """Base: subclasses implement ``_eval(t_array) -> (p, dp, ddp)`` with arrays (n, 4)."""

    def eval(self, t):
        if isinstance(t, np.ndarray) and t.ndim == 1:
            return self._eval(t)                  # the controllers' hot path
        scalar = np.ndim(t) == 0
        p, dp, ddp = self._eval(np.atleast_1d(np.asarray(t, dtype=float)))
        if scalar:
            return p[0], dp[0], ddp[0]
        return p, dp, ddp

    def _eval(self, t):  # pragma: no cover - abstract
        raise NotImplementedError


class Lissajous(Reference):
    """Each axis ``A sin(w t) + c``: the paper's Table 2 and Table 7 trajectories."""

    def __init__(self, amp, freq, offset):
        self.A, self.w, self.c = (np.asarray(v, float) for v in (amp, freq, offset))
        self._Aw, self._Aww = self.A * self.w, -self.A * self.w ** 2

    def _eval(self, t):
        wt = t[:, None] * self.w
        s = np.sin(wt)
        return self.A * s + self.c, self._Aw * np.cos(wt), self._Aww * s


class FigureEight(Reference):
    """Gerono lemniscate x = cx + a sin(w t), y = cy + a sin(w t) cos(w t), constant z and yaw."""

    def __init__(self, a, w, center, psi):
        self.a, self.w = a, w
        self.center, self.psi = np.asarray(center, float), psi

    def _eval(self, t):
        a, w = self.a, self.w
        s, c = np.sin(w * t), np.cos(w * t)
        s2, c2 = np.sin(2 * w * t), np.cos(2 * w * t)
        n = t.shape[0]
        p = np.column_stack([self.center[0] + a * s, self.center[1] + 0.5 * a * s2,
                             np.full(n, self.center[2]), np.full(n, self.psi)])
        dp = np.column_stack([a * w * c, a * w * c2, np.zeros(n), np.zeros(n)])
        ddp = np.column_stack([-a * w * w * s, -2 * a * w * w * s2, np.zeros(n), np.zeros(n)])
        return p, dp, ddp


class Steps(Reference):
    """Piecewise-constant set points: ``points[i]`` holds from ``times[i]`` on (derivatives 0)."""

    def __init__(self, times, points):
        self.times = np.asarray(times, float)
        self.points = np.asarray(points, float)

    def _eval(self, t):
        idx = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, None)
        p = self.points[idx]
        return p, np.zeros_like(p), np.zeros_like(p)


class Sampled(Reference):
    """A trajectory read from CSV (t, x, y, z, psi): a C2 cubic spline and its derivatives."""

    def __init__(self, t, p):
        self.spline = CubicSpline(t, p, axis=0, bc_type="natural")
        self.t0, self.t1 = float(t[0]), float(t[-1])

    def _eval(self, t):
        tc = np.clip(t, self.t0, self.t1)
        inside = ((t >= self.t0) & (t <= self.t1))[:, None]
        return (self.spline(tc), self.spline(tc, 1) * inside, self.spline(tc, 2) * inside)


def _axis_triplet(value, key):
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return np.array([0.0, 0.0, float(value)])
    return check_vector(value, key, 3)


def make_reference(spec: dict, key: str, base_dir: Path | None = None) -> Reference:
    """Build a reference from a recipe scenario's ``reference`` block (strictly checked)."""
    if not isinstance(spec, dict) or "type" not in spec:
        raise RecipeError(f"{key}: needs a 'type' (lissajous, setpoint, steps, figure_eight, csv)")
    kind = check_choice(spec["type"], f"{key}.type",
                        ("lissajous", "setpoint", "steps", "figure_eight", "csv"))
    if kind == "lissajous":
        spec = check_keys(spec, key, ("type", *AXES), required=("x", "y", "z"))
        trip = np.array([_axis_triplet(spec.get(a, 0.0), f"{key}.{a}") for a in AXES])
        return Lissajous(trip[:, 0], trip[:, 1], trip[:, 2])
    if kind == "setpoint":
        spec = check_keys(spec, key, ("type", "position", "yaw"), required=("position",))
        pos = check_vector(spec["position"], f"{key}.position", 3)
        yaw = check_float(spec.get("yaw", 0.0), f"{key}.yaw")
        return Steps([0.0], [np.append(pos, yaw)])
    if kind == "steps":
        spec = check_keys(spec, key, ("type", "times", "positions", "yaws"),
                          required=("times", "positions"))
        times = check_vector(spec["times"], f"{key}.times")
        if times.shape[0] == 0 or np.any(np.diff(times) <= 0):
            raise RecipeError(f"{key}.times should be a non-empty increasing list")
        pos = np.asarray(spec["positions"], dtype=float) if isinstance(spec["positions"], list) \
            else None
        if pos is None or pos.shape != (times.shape[0], 3):
            raise RecipeError(f"{key}.positions has shape {None if pos is None else pos.shape} "
                              f"but should be ({times.shape[0]}, 3)")
        yaws = check_vector(spec.get("yaws", [0.0] * times.shape[0]), f"{key}.yaws",
                            times.shape[0])
        return Steps(times, np.column_stack([pos, yaws]))
    if kind == "figure_eight":
        spec = check_keys(spec, key, ("type", "amplitude", "omega", "center", "yaw"))
        return FigureEight(check_float(spec.get("amplitude", 2.0), f"{key}.amplitude", positive=True),
                           check_float(spec.get("omega", 0.5), f"{key}.omega", positive=True),
                           check_vector(spec.get("center", [0, 0, 1]), f"{key}.center", 3),
                           check_float(spec.get("yaw", 0.0), f"{key}.yaw"))
    spec = check_keys(spec, key, ("type", "path"), required=("path",))
    path = Path(spec["path"])
    if base_dir is not None and not path.is_absolute():
        path = base_dir / path
    try:
        df = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise RecipeError(f"{key}.path: cannot read {path}: {exc}") from None
    missing = [c for c in ("t", *AXES) if c not in df.columns]
    if missing:
        raise RecipeError(f"{path}: missing column '{missing[0]}' (a reference CSV needs "
                          "t, x, y, z, psi)")
    t = df["t"].to_numpy(float)
    p = df[list(AXES)].to_numpy(float)
    if t.shape[0] < 4 or not np.all(np.isfinite(p)) or np.any(np.diff(t) <= 0):
        raise RecipeError(f"{path}: needs at least 4 finite rows with increasing t")
    return Sampled(t, p)
