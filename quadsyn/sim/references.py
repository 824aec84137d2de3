"""Reference trajectories for position and yaw, with analytic or interpolated derivatives.

Every reference answers ``eval(t) -> (p, dp, ddp)``: position/yaw (x, y, z, psi) and its first and
second time derivatives, each of shape (4,) for a scalar ``t`` or (len(t), 4) for an array.

A recipe names a reference by ``type``; ``REFERENCES`` maps each type to its spec class (parsed
when the recipe is loaded; ``spec.make()`` builds the reference). A new reference is one class
and one registry line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checks import check_file, check_matrix, check_vector, short
from ..errors import RecipeError
from ..spec import (
    Spec,
    TypedSpec,
    choice,
    described,
    internal,
    name_map,
    number,
    option,
    parse_typed,
    required,
    text,
    vector,
)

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
        from scipy.interpolate import CubicSpline  # here: it imports scipy.optimize (~0.5 s)
        self.spline = CubicSpline(t, p, axis=0, bc_type="natural")
        self.t0, self.t1 = float(t[0]), float(t[-1])

    def _eval(self, t):
        tc = np.clip(t, self.t0, self.t1)
        inside = ((t >= self.t0) & (t <= self.t1))[:, None]
        return (self.spline(tc), self.spline(tc, 1) * inside, self.spline(tc, 2) * inside)


class SampledWithRate(Reference):
    """A trajectory logged with its rate: the C1 cubic Hermite spline through the samples and
    their logged derivatives (so p and dp equal the logged values at the samples; ddp is the
    spline's)."""

    def __init__(self, t, p, dp):
        from scipy.interpolate import CubicHermiteSpline
        self.spline = CubicHermiteSpline(t, p, dp, axis=0)
        self.t0, self.t1 = float(t[0]), float(t[-1])

    def _eval(self, t):
        tc = np.clip(t, self.t0, self.t1)
        inside = ((t >= self.t0) & (t <= self.t1))[:, None]
        return (self.spline(tc), self.spline(tc, 1) * inside, self.spline(tc, 2) * inside)


def desired_reference(log) -> Reference:
    """The desired trajectory of a logged tracking flight as a reference: through the logged
    desired velocity where the log carries it (:class:`SampledWithRate`), else a C2 spline of
    the desired poses (:class:`Sampled`)."""
    p = _unwrapped(log.desired)
    if log.desired_rate is not None:
        return SampledWithRate(log.t, p, log.desired_rate)
    return Sampled(log.t, p)


# -- specs: one class per recipe ``type`` and one registry line ------------------------------
@described('vector of 3 or float', '|amplitude| + |offset| <= 1e4, |frequency| <= 100')
def _axis_triplet(value, key):
    """A Lissajous axis: ``[amplitude, angular frequency, offset]``, or a number (the offset)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [0.0, 0.0, value]
    v = check_vector(value, key, 3)
    if abs(v[0]) + abs(v[2]) > 1e4 or abs(v[1]) > 100:
        raise RecipeError(f"{key} = {v.tolist()} is beyond a flight's range (amplitude + offset "
                          "at most 1e4 m, angular frequency at most 100 rad/s)")
    return v


@dataclass(frozen=True)
class LissajousSpec(TypedSpec):
    """``type: lissajous``: each axis ``[A, w, c]`` (``A sin(w t) + c``) or a constant."""

    x: np.ndarray = required(_axis_triplet,
                             doc="[amplitude, angular frequency, offset], or a "
                                 "constant", unit="m, rad/s, m")
    y: np.ndarray = required(_axis_triplet,
                             doc="[amplitude, angular frequency, offset], or a "
                                 "constant", unit="m, rad/s, m")
    z: np.ndarray = required(_axis_triplet,
                             doc="[amplitude, angular frequency, offset], or a "
                                 "constant", unit="m, rad/s, m")
    psi: np.ndarray = option(_axis_triplet, np.zeros(3),
                             doc="[amplitude, angular frequency, offset], or a "
                                 "constant", unit="rad, rad/s, rad")

    def make(self) -> Reference:
        trip = np.array([self.x, self.y, self.z, self.psi])
        return Lissajous(trip[:, 0], trip[:, 1], trip[:, 2])


@dataclass(frozen=True)
class SetpointSpec(TypedSpec):
    """``type: setpoint``: one position and yaw held from t = 0."""

    position: np.ndarray = required(vector(3), doc="the position held", unit="m")
    yaw: float = option(number(), 0.0, doc="the yaw held", unit="rad")

    def make(self) -> Reference:
        return Steps([0.0], [np.append(self.position, self.yaw)])


@described('vector', 'non-empty, increasing')
def _times(value, key):
    times = check_vector(value, key)
    if times.shape[0] == 0 or np.any(np.diff(times) <= 0):
        raise RecipeError(f"{key} should be a non-empty increasing list but is "
                          f"{short(times.tolist())}")
    return times


@described('n x 3 matrix', 'one row per time')
def _points(value, key):
    if not isinstance(value, list) or not value:
        raise RecipeError(f"{key} should be a list of [x, y, z] but is {short(value)}")
    return check_matrix(value, key, (len(value), 3))


@dataclass(frozen=True)
class StepsSpec(TypedSpec):
    """``type: steps``: ``positions[i]`` (and ``yaws[i]``) from ``times[i]`` on."""

    times: np.ndarray = required(_times, doc="increasing times at which each step starts", unit="s")
    positions: np.ndarray = required(_points, doc="one [x, y, z] per time", unit="m")
    yaws: np.ndarray | None = option(vector(), None, doc="one yaw per time (null: 0)", unit="rad")

    def check(self, key, ctx):
        n = self.times.shape[0]
        if self.positions.shape != (n, 3):
            raise RecipeError(f"{key}.positions has shape {self.positions.shape} but should be "
                              f"({n}, 3) (one row per time)")
        if self.yaws is not None and self.yaws.shape != (n,):
            raise RecipeError(f"{key}.yaws has shape {self.yaws.shape} but should be ({n},)")

    def make(self) -> Reference:
        yaws = np.zeros(self.times.shape[0]) if self.yaws is None else self.yaws
        return Steps(self.times, np.column_stack([self.positions, yaws]))


@dataclass(frozen=True)
class FigureEightSpec(TypedSpec):
    """``type: figure_eight``: the Gerono lemniscate of :class:`FigureEight`."""

    amplitude: float = option(number(positive=True), 2.0, doc="size of the figure eight", unit="m")
    omega: float = option(number(positive=True), 0.5, doc="angular frequency", unit="rad/s")
    center: np.ndarray = option(vector(3), np.array([0.0, 0.0, 1.0]),
                                doc="centre of the figure eight", unit="m")
    yaw: float = option(number(), 0.0, doc="the yaw held", unit="rad")

    def make(self) -> Reference:
        return FigureEight(self.amplitude, self.omega, self.center, self.yaw)


def read_reference_csv(path: Path, key: str) -> tuple[np.ndarray, np.ndarray]:
    """(t, p) from a reference CSV with columns t, x, y, z, psi (checked)."""
    import pandas as pd  # here: pandas costs ~0.3 s to import
    try:
        df = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError,
            UnicodeDecodeError) as exc:
        raise RecipeError(f"{key}: cannot read {path}: {exc}") from None
    missing = [c for c in ("t", *AXES) if c not in df.columns]
    if missing:
        raise RecipeError(f"{key}: {path} has no column '{missing[0]}' (a reference CSV needs "
                          "t, x, y, z, psi)")
    try:
        t = df["t"].to_numpy(float)
        p = df[list(AXES)].to_numpy(float)
    except ValueError:
        raise RecipeError(f"{key}: {path}: columns t, x, y, z, psi should hold numbers") from None
    if t.shape[0] < 4 or not np.all(np.isfinite(p)) or np.any(np.diff(t) <= 0):
        raise RecipeError(f"{key}: {path} should have at least 4 finite rows with increasing t "
                          f"but has {t.shape[0]} rows")
    return t, p


@dataclass(frozen=True)
class CsvSpec(TypedSpec):
    """``type: csv``: a file with columns t, x, y, z, psi (relative to the recipe's folder)."""

    path: str = required(text(),
                         doc="a CSV with columns t, x, y, z, psi (relative to the recipe's folder)")
    resolved: Path | None = internal()

    def check(self, key, ctx):
        path = Path(self.path)
        base = getattr(ctx, "base_dir", None)
        if base is not None and not path.is_absolute():
            path = Path(base) / path
        check_file(path, f"{key}.path", "a reference CSV with columns t, x, y, z, psi")
        read_reference_csv(path, f"{key}.path")
        return self.replace(resolved=path)

    def make(self) -> Reference:
        return Sampled(*read_reference_csv(self.resolved or Path(self.path), "reference.path"))


@dataclass(frozen=True)
class LogSpec(TypedSpec):
    """``type: log``: the desired trajectory (x_d, y_d, z_d, psi_d) of a logged closed-loop
    flight, read by :mod:`quadsyn.logs` (``variables`` for MATLAB, ``columns`` for CSV); a C2
    spline through it, or the Hermite spline through it and its logged rate when the log maps
    ``x_d_dot .. psi_d_dot`` (:func:`desired_reference`). ``initial: from_log`` starts from
    the flight's first pose and velocity and ``compare: flown`` scores the flight's own errors
    (:meth:`flown_error`)."""

    path: str = required(text(), doc="the logged flight (relative to the recipe's folder)")
    format: str = option(choice("auto", "csv", "mat", "ulog"), "auto",
                         doc="the log's format (auto: from the file name)")
    variables: dict | None = option(name_map(), None,
                                    doc="mat: canonical name -> 'var' or 'var[row]'")
    columns: dict | None = option(name_map(), None, doc="csv: canonical name -> column in the file")
    time: str = option(choice("measured", "nominal"), "measured",
                       doc="measured: the logged timestamps; nominal: a fixed dt")
    resolved: Path | None = internal()

    def check(self, key, ctx):
        if self.variables is not None and self.columns is not None:
            raise RecipeError(f"{key}: give variables (MATLAB) or columns (CSV), not both")
        path = Path(self.path)
        base = getattr(ctx, "base_dir", None)
        if base is not None and not path.is_absolute():
            path = Path(base) / path
        check_file(path, f"{key}.path", "a logged flight with a desired trajectory")
        spec = self.replace(resolved=path)
        spec.log(key)                                  # read and checked at load time
        return spec

    def log(self, key: str = "reference"):
        """The flight log (read once per process)."""
        return _read_log(str(self.resolved or self.path), self.format,
                         tuple(sorted((self.columns or {}).items())),
                         tuple(sorted((self.variables or {}).items())), self.time, key)

    def make(self) -> Reference:
        return desired_reference(self.log())

    def flown_error(self, t: np.ndarray) -> np.ndarray:
        """The logged flight's own error desired - flown (yaw wrapped) at the times ``t``
        (linear interpolation; NaN beyond the log's end)."""
        log = self.log()
        e = log.desired - log.eta
        e[:, 3] = np.angle(np.exp(1j * e[:, 3]))
        return np.column_stack([np.interp(t, log.t, e[:, j], right=np.nan) for j in range(4)])

    def initial_mapping(self, level: str) -> dict:
        """The flight's first pose and velocity as an ``initial`` mapping of ``level``."""
        log = self.log()
        eta, mu = log.eta[0], log.mu[0]
        c, s = np.cos(eta[3]), np.sin(eta[3])
        v = [c * mu[0] - s * mu[1], s * mu[0] + c * mu[1], mu[2]]
        if level == "velocity":
            return {"eta": eta.tolist(), "mu": mu.tolist()}
        if level == "thrust_attitude":
            return {"position": eta[:3].tolist(), "velocity": v}
        return {"position": eta[:3].tolist(), "yaw": float(eta[3]), "velocity": v}


def _unwrapped(p: np.ndarray) -> np.ndarray:
    p = np.array(p, float)
    p[:, 3] = np.unwrap(p[:, 3])
    return p


# the logs read in this process, by their reading arguments and the file's state (not by the
# recipe key, which only names them in errors): a log rewritten since is read again; bounded:
# past LOGS_KEPT the oldest is dropped (read again if needed). Sweep workers never read logs:
# the client sends them the built reference (quadsyn.stages.fly.Flight).
_LOGS: dict = {}
LOGS_KEPT = 16


def _file_state(path) -> tuple:
    """(size, mtime_ns, inode) of a file, or of each file of a folder (a ROS 2 bag)."""
    import os
    p = Path(path)
    try:
        files = sorted(q for q in p.iterdir() if q.is_file()) if p.is_dir() else [p]
        return tuple((st.st_size, st.st_mtime_ns, st.st_ino) for st in map(os.stat, files))
    except OSError:
        return ()


def _read_log(path, fmt, columns, variables, time, key):
    """A logged flight with its desired trajectory, cached by its reading arguments and the
    file's size, modification time and inode."""
    from ..errors import QuadsynError
    from ..logs.readers import read_log
    k = (path, _file_state(path), fmt, columns, variables, time)
    if k not in _LOGS:
        try:
            log = read_log(path, fmt, dict(columns) or None, time,
                           variables=dict(variables) or None, key=key)
        except QuadsynError as exc:
            raise RecipeError(f"{key}.path: {exc}") from None
        if log.desired is None:
            raise RecipeError(f"{key}.path: {path} has no desired trajectory (map x_d, y_d, z_d, "
                              "psi_d with variables or columns)")
        while len(_LOGS) >= LOGS_KEPT:
            _LOGS.pop(next(iter(_LOGS)))
        _LOGS[k] = log
    return _LOGS[k]


REFERENCES: dict[str, type[Spec]] = {
    "lissajous": LissajousSpec,
    "setpoint": SetpointSpec,
    "steps": StepsSpec,
    "figure_eight": FigureEightSpec,
    "csv": CsvSpec,
    "log": LogSpec,
}


@dataclass(frozen=True)
class _Where:
    base_dir: Path | None


def parse_reference(value, key: str, ctx=None) -> Spec:
    """A scenario's ``reference`` block parsed into its type's spec (``ctx.base_dir`` resolves
    relative paths)."""
    if not isinstance(value, dict) or "type" not in value:
        raise RecipeError(f"{key}: needs a 'type' ({', '.join(REFERENCES)})")
    return parse_typed(REFERENCES, value, key, ctx)


def make_reference(spec: dict, key: str, base_dir: Path | None = None) -> Reference:
    """Build a reference from a recipe ``reference`` mapping (parsed and checked)."""
    return parse_reference(spec, key, _Where(base_dir)).make()
