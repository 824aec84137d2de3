"""The canonical flight log and the one validating function every reader passes its data through.

Readers (CSV, MATLAB, ULog) only locate the signals; :func:`make_flight_log` checks and cleans
them the same way for every format: finite values, strictly increasing time, body-frame
velocities, unwrapped yaw. Repairs are announced with a :class:`DataWarning` that says what was
done to how many samples; what cannot be repaired is a :class:`~quadsyn.errors.LogError`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import LogError

ETA = ("x", "y", "z", "psi")
MU = ("u_l", "u_m", "u_n", "omega")
MU_WORLD = ("vx", "vy", "vz", "psi_rate")
MU_REF = ("u_l_ref", "u_m_ref", "u_n_ref", "omega_ref")
DESIRED = ("x_d", "y_d", "z_d", "psi_d")   # optional: the desired trajectory of a tracking flight
DESIRED_RATE = ("x_d_dot", "y_d_dot", "z_d_dot", "psi_d_dot")   # optional: its rate (world frame)
MU_CMD = ("u_l_c", "u_m_c", "u_n_c", "omega_c")   # optional: a kinematic law's output (body frame)
OPTIONAL = {"desired": (DESIRED, "desired trajectory"),
            "desired_rate": (DESIRED_RATE, "desired velocity"),
            "mu_c": (MU_CMD, "kinematic command")}   # FlightLog field -> (names, what)

MIN_SAMPLES = 50
MAX_LOG_ROWS = 1_000_000   # samples in one log: an hour at 100 Hz is 360,000; this is 2.8 h
#   at 100 Hz (9 h at 30 Hz). Each identify pass (delay grid, output error) is linear in it:
#   benchmarks/large_logs.py times the reading and identify at this size
MIN_DURATION_S = 5.0
GAP_WARN = 3.0      # steps longer than this many median steps are reported
GAP_REFUSE = 10.0   # ... and longer than this are refused: the hold assumption breaks across them
MAX_BAD_FRACTION = 0.2
PERIOD_RANGE_S = (1e-4, 0.5)   # plausible median sample period of a flight log [s]
# The velocity scale check (:func:`_check_velocity`): per logged velocity column, the
# least-squares ratio of the logged velocity to the derivative of the logged pose, both averaged
# over VELOCITY_WINDOW_S (the derivative is then a difference of positions across the window:
# no noise amplification; the first null of the window is at 2 Hz, above the velocity loops'
# bandwidth). On the real logs of ../shared/data (M100 Test1-4 and its closed-loop flight,
# measured and nominal time; hexacopter Prueba9 and Prueba1; benchmarks/unit_mistakes.py
# prints them) every moving axis lies within 0.62-1.09 (the M100's y axis of Test4 is the
# lowest: its velocity reads 0.65 of its position's derivative, a logger matter, not a unit).
VELOCITY_WINDOW_S = 0.5
MOTION_MPS = 0.1          # an axis moving less (RMS, m/s or rad/s) is not checked: too little
SCALE_OK = (0.55, 1.4)    # outside: a DataWarning. x2 and x0.5 of every clean log leave it on
#   at least one axis (clean per-log max x 2 >= 1.71, clean per-log min x 0.5 <= 0.49), and
#   the clean 0.62-1.09 keeps 13 % / 28 % to its edges
SCALE_REFUSE = (0.4, 2.5)  # outside: a LogError. km/h (x3.6) puts the slowest clean log's
#   fastest axis at 3.1; a clean axis is 55 % / 130 % inside
AXIS_SPREAD = 1.42        # the largest over the smallest scale of the moving translational axes
#   above which the one farthest from the others is warned (a column scaled alone): clean logs
#   spread 1.09-1.31 (Test4's 0.86 / 0.65 the widest); x2 or x0.5 of one axis spreads every
#   clean log by >= 2 / 1.31 = 1.53, inside SCALE_OK on Test4's slow y (1.30); 1.42 is midway
SHAPE_MIN = 0.7           # correlation of the two below which only SCALE_REFUSE applies (to
#   their RMS ratio): the clean M100 and hexacopter axes agree at 0.78-1.00; the PX4 sample's
#   6.5 s hop at 0.49 (its vz estimate lags the position by ~1.5 s while the EKF settles)
UNIT_FACTORS = {2.0: "x2", 0.5: "x0.5", 3.6: "in km/h (x3.6)", 1 / 3.6: "x1/3.6", 10.0: "x10",
                0.1: "x0.1", 100.0: "x100", 0.01: "x0.01", 1000.0: "in mm/s (x1000)",
                0.001: "x0.001"}
YAW_FACTORS = {**{k: v for k, v in UNIT_FACTORS.items() if k not in (3.6, 1 / 3.6, 1000.0)},
               180 / np.pi: "in degrees (x57.3)", np.pi / 180: "x1/57.3 (radians read as "
                                                                "degrees)"}
UNIT_MATCH = 1.3          # a measured factor within this factor of a known one is named
PRE_HISTORY_S = 1.0  # commands kept from before a cut: longer than any input delay we search


class DataWarning(UserWarning):
    """A log was repaired; the message says what was done and to how many samples."""


@dataclass(frozen=True)
class FlightLog:
    """One flight in canonical form.

    Attributes
    ----------
    source : str
        Where it came from (a path), used in every message about it.
    t : ndarray, shape (N,)
        Time [s], strictly increasing, starting at 0; steps may be irregular.
    eta : ndarray, shape (N, 4)
        Position x, y, z [m] and yaw psi [rad, unwrapped].
    mu : ndarray, shape (N, 4)
        Body-frame velocities u_l, u_m, u_n [m/s] and yaw rate omega [rad/s].
    mu_ref : ndarray, shape (N, 4)
        Commanded body velocities and yaw rate, sent at t[k] and held until t[k+1].
    notes : tuple of str
        The repairs that were made while reading.
    pre_t, pre_mu_ref : ndarray, shapes (H,), (H, 4)
        Commands sent before t = 0 that may still be in flight through the input delay (a log
        cut from a longer one keeps the last second before the cut); empty for a whole log.
    desired : ndarray, shape (N, 4), or None
        The desired trajectory x_d, y_d, z_d, psi_d of a tracking flight, when logged.
    desired_rate : ndarray, shape (N, 4), or None
        Its time derivative x_d_dot, y_d_dot, z_d_dot, psi_d_dot (world frame) as the flight
        code had it, when logged.
    mu_c : ndarray, shape (N, 4), or None
        The kinematic command u_l_c, u_m_c, u_n_c, omega_c (body frame) of a cascaded tracking
        law (the output of eq. 25 before the dynamic compensation), when logged.
    """

    source: str
    t: np.ndarray
    eta: np.ndarray
    mu: np.ndarray
    mu_ref: np.ndarray
    notes: tuple[str, ...] = field(default=())
    pre_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    pre_mu_ref: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    desired: np.ndarray | None = None
    desired_rate: np.ndarray | None = None
    mu_c: np.ndarray | None = None

    @property
    def name(self) -> str:
        """The file name without folders (figure titles, tables)."""
        return self.source.replace("\\", "/").rsplit("/", 1)[-1]

    @property
    def n(self) -> int:
        return self.t.shape[0]

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def slice(self, start: int, stop: int | None = None, suffix: str = "") -> FlightLog:
        """The samples ``start:stop`` as a log of its own, time restarting at 0."""
        sl = np.s_[start:stop]
        t = self.t[sl]
        pre = (self.t < t[0]) & (self.t >= t[0] - PRE_HISTORY_S)
        opt = {k: None if getattr(self, k) is None else getattr(self, k)[sl] for k in OPTIONAL}
        return FlightLog(self.source + suffix, t - t[0], self.eta[sl], self.mu[sl],
                         self.mu_ref[sl], self.notes, self.t[pre] - t[0], self.mu_ref[pre],
                         **opt)


def world_to_body(psi: np.ndarray, v_world: np.ndarray) -> np.ndarray:
    """Rotate world-frame (vx, vy, vz, psi_rate) into body (u_l, u_m, u_n, omega) with Rz(psi)'."""
    c, s = np.cos(psi), np.sin(psi)
    vx, vy = v_world[:, 0], v_world[:, 1]
    # [u_l; u_m] = Rz(psi)' [vx; vy]
    return np.column_stack([c * vx + s * vy, -s * vx + c * vy, v_world[:, 2], v_world[:, 3]])


def _as_columns(name: str, value, n: int | None, source: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[1] != 4 or (n is not None and arr.shape[0] != n):
        want = f"({n if n is not None else 'N'}, 4)"
        raise LogError(f"{source}: {name} has shape {arr.shape} but should be {want}")
    return arr


def make_flight_log(source: str, t, eta, mu_ref, mu=None, v_world=None,
                    notes: tuple[str, ...] = (), desired=None, desired_rate=None,
                    mu_c=None) -> FlightLog:
    """Check, clean and canonicalize one flight.

    Parameters
    ----------
    source : str
        The file the data came from (named in every message).
    t : array_like, shape (N,)
        Time stamps [s] as logged (not necessarily starting at 0).
    eta : array_like, shape (N, 4)
        x, y, z, psi. Yaw is unwrapped here.
    mu_ref : array_like, shape (N, 4)
        Body-frame commands.
    mu, v_world : array_like, shape (N, 4)
        Measured velocity, either in the body frame (``mu``) or in the world frame
        (``v_world``: vx, vy, vz, psi_rate), which is rotated with the same sample's yaw.
    desired : array_like, shape (N, 4), optional
        The desired trajectory (x_d, y_d, z_d, psi_d) of a tracking flight.
    desired_rate, mu_c : array_like, shape (N, 4), optional
        Its rate (world frame) and the kinematic command (body frame), as the flight code had
        them; kept, cut and cleaned with the other signals (never rotated or unwrapped).

    Returns
    -------
    FlightLog

    Raises
    ------
    LogError
        Non-increasing time, gaps too long to hold a command across, too many non-finite
        rows, or a log too short to fit.
    """
    notes = list(notes)
    t = np.asarray(t, dtype=float).ravel()
    n = t.shape[0]
    if n > MAX_LOG_ROWS:
        raise LogError(f"{source}: has {n:,} samples, more than the {MAX_LOG_ROWS:,} quadsyn "
                       "fits in one log; cut the flight into pieces (or resample it)")
    eta = _as_columns("position/yaw (x, y, z, psi)", eta, n, source)
    mu_ref = _as_columns("commands (u_l_ref, u_m_ref, u_n_ref, omega_ref)", mu_ref, n, source)
    if (mu is None) == (v_world is None):
        raise LogError(f"{source}: needs measured velocity either in the body frame "
                       f"({', '.join(MU)}) or in the world frame ({', '.join(MU_WORLD)})")
    vel = _as_columns("velocity", mu if mu is not None else v_world, n, source)
    opt = {k: None if v is None else _as_columns(OPTIONAL[k][1], v, n, source)
           for k, v in (("desired", desired), ("desired_rate", desired_rate), ("mu_c", mu_c))}

    # non-finite rows: dropped (time is kept, so the step across them is simply longer)
    finite = np.isfinite(t) & np.all(np.isfinite(eta), 1) & np.all(np.isfinite(mu_ref), 1) \
        & np.all(np.isfinite(vel), 1)
    bad = int(n - finite.sum())
    if bad:
        if bad > MAX_BAD_FRACTION * n:
            raise LogError(f"{source}: {bad} of {n} samples hold NaN or inf values "
                           f"(more than {MAX_BAD_FRACTION:.0%}); refusing to fit on it")
        first = int(np.flatnonzero(~finite)[0])
        _note(notes, source,
              f"dropped {bad} sample(s) with NaN or inf values (first at index {first})")
        t, eta, mu_ref, vel = t[finite], eta[finite], mu_ref[finite], vel[finite]
        opt = {k: None if v is None else v[finite] for k, v in opt.items()}

    dt = np.diff(t)
    if np.any(dt < 0):
        k = int(np.flatnonzero(dt < 0)[0])
        raise LogError(f"{source}: time is not increasing: t[{k + 1}] = {t[k + 1]:.6g} s comes "
                       f"after t[{k}] = {t[k]:.6g} s")
    dup = dt == 0
    if np.any(dup):
        keep = np.concatenate([[True], ~dup])
        _note(notes, source, f"dropped {int(dup.sum())} sample(s) with a duplicated timestamp "
                             f"(first at t = {t[1:][dup][0]:.6g} s), keeping the first of each")
        t, eta, mu_ref, vel = t[keep], eta[keep], mu_ref[keep], vel[keep]
        opt = {k: None if v is None else v[keep] for k, v in opt.items()}
        dt = np.diff(t)

    if t.shape[0] < MIN_SAMPLES or (t.shape[0] and t[-1] - t[0] < MIN_DURATION_S):
        span = t[-1] - t[0] if t.shape[0] else 0.0
        raise LogError(f"{source}: too short to fit: {t.shape[0]} samples over {span:.3g} s "
                       f"(need at least {MIN_SAMPLES} samples and {MIN_DURATION_S:g} s)")

    med = float(np.median(dt))
    long = dt > GAP_WARN * med
    if np.any(dt > GAP_REFUSE * med):
        k = int(np.argmax(dt))
        raise LogError(f"{source}: gap of {dt[k]:.3g} s at t = {t[k]:.6g} s is longer than "
                       f"{GAP_REFUSE:g} median steps ({med:.3g} s); split the log there")
    if np.any(long):
        _note(notes, source, f"{int(long.sum())} step(s) longer than {GAP_WARN:g} median steps "
                             f"(longest {dt.max():.3g} s); kept on the measured time grid")

    _check_time_unit(source, med)
    eta = eta.copy()
    _check_yaw_unit(source, eta[:, 3], vel[:, 3], dt, notes)
    eta[:, 3] = np.unwrap(eta[:, 3])
    body = mu is not None
    mu = vel if body else world_to_body(eta[:, 3], vel)
    _check_velocity(source, t, eta, mu if body else vel, body, med, notes)
    opt = {k: None if v is None else v.copy() for k, v in opt.items()}
    if opt["desired"] is not None:
        opt["desired"][:, 3] = np.unwrap(opt["desired"][:, 3])
    return FlightLog(source, t - t[0], eta, mu, mu_ref.copy(), tuple(notes), **opt)


def optional_groups(source, given, key: str) -> dict:
    """FlightLog field -> its four names, for the optional rate and command groups mapped;
    a group mapped in part is a LogError naming the first name missing."""
    out = {}
    for group in ("desired_rate", "mu_c"):
        names, what = OPTIONAL[group]
        have = [c for c in names if c in given]
        if have and len(have) < 4:
            missing = next(c for c in names if c not in given)
            raise LogError(f"{source}: {key} has {have[0]} but not '{missing}' ({what}: needs "
                           f"{', '.join(names)})")
        if have:
            out[group] = names
    return out


def _check_time_unit(source: str, med: float) -> None:
    """Refuse time that is not in seconds (milliseconds, microseconds, the sample index)."""
    lo, hi = PERIOD_RANGE_S
    if lo <= med <= hi:
        return
    guess = ("the sample index" if abs(med - 1.0) < 1e-9 else
             "milliseconds" if 1e-4 * 1e3 <= med <= hi * 1e3 else
             "microseconds" if med > hi * 1e3 else "a unit smaller than seconds")
    raise LogError(f"{source}: the median sample period is {med:.4g} s, outside the "
                   f"{lo:g}-{hi:g} s of a flight log: the time column looks like {guess} "
                   "(quadsyn reads time in seconds)")


def _check_yaw_unit(source: str, psi, rate, dt, notes: list) -> None:
    """Refuse yaw logged in degrees: its derivative is ~57x the logged yaw rate."""
    dpsi = np.diff(psi)
    rms_rate = float(np.sqrt(np.mean(rate ** 2)))
    if rms_rate > 0.05:
        wrapped = np.abs(dpsi) > np.pi                 # a +-pi wrap is not a rate
        if np.any(~wrapped):
            ratio = float(np.sqrt(np.mean((dpsi[~wrapped] / dt[~wrapped]) ** 2))) / rms_rate
            if ratio > 20.0:
                raise LogError(f"{source}: psi changes {ratio:.3g} times faster than the logged "
                               "yaw rate: yaw looks like degrees (quadsyn reads radians)")
    elif np.max(np.abs(psi)) > 2 * np.pi + 0.1:
        _note(notes, source, f"yaw reaches {np.max(np.abs(psi)):.4g}: more than a turn; if it "
                             "is in degrees, convert it to radians")


def unit_guess(factor: float, what: str, yaw: bool = False) -> str:
    """What a scale ``factor`` found on ``what`` (e.g. "the velocities") most likely is."""
    if not factor > 0:
        return (f"{what} have the opposite sign: check the frame (NED against quadsyn's z-up "
                "world) and which columns hold what")
    table = YAW_FACTORS if yaw else UNIT_FACTORS
    k = min(table, key=lambda f: abs(np.log(factor / f)))
    if abs(np.log(factor / k)) <= np.log(UNIT_MATCH):
        return f"are {what} {table[k]}?"
    return f"are {what} scaled by {factor:.3g}?"


def window_mean(t: np.ndarray, y: np.ndarray, width: float):
    """(centres, means): the mean of each column of ``y`` over [t - width/2, t + width/2] for
    every sample whose window lies inside the log (trapezoids on the irregular grid)."""
    steps = 0.5 * (y[1:] + y[:-1]) * np.diff(t)[:, None]
    cum = np.vstack([np.zeros((1, y.shape[1])), np.cumsum(steps, axis=0)])
    inside = (t - width / 2 >= t[0]) & (t + width / 2 <= t[-1])
    lo, hi = t[inside] - width / 2, t[inside] + width / 2
    return inside, np.column_stack([(np.interp(hi, t, cum[:, j]) - np.interp(lo, t, cum[:, j]))
                                    / width for j in range(y.shape[1])])


def velocity_scales(t, eta, vel, body: bool, width: float):
    """Per logged velocity column: (scale, rms_ratio, shape), NaN where the axis does not move.

    ``scale`` is the least-squares ratio of the logged velocity to the derivative of the logged
    pose (in the frame the velocity was logged in), both averaged over ``width`` seconds;
    ``rms_ratio`` the ratio of their RMS; ``shape`` their correlation (how far the two agree
    in shape, which the least-squares ratio needs to mean a scale)."""
    inside, v = window_mean(t, vel, width)
    lo, hi = t[inside] - width / 2, t[inside] + width / 2
    d = np.column_stack([(np.interp(hi, t, eta[:, j]) - np.interp(lo, t, eta[:, j])) / width
                         for j in range(4)])
    if body:                                  # the pose's derivative into the body frame
        d = world_to_body(eta[inside, 3], d)
    rms_d, rms_v = np.sqrt(np.mean(d ** 2, 0)), np.sqrt(np.mean(v ** 2, 0))
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.sum(v * d, 0) / np.sum(d * d, 0)
        shape = np.sum(v * d, 0) / np.sqrt(np.sum(d * d, 0) * np.sum(v * v, 0))
        rms_ratio = rms_v / np.maximum(rms_d, 1e-12)
    scale[rms_d < MOTION_MPS] = np.nan
    shape[rms_d < MOTION_MPS] = np.nan
    rms_ratio[np.maximum(rms_d, rms_v) < MOTION_MPS] = np.nan
    return scale, rms_ratio, shape


def _check_velocity(source: str, t, eta, vel, body: bool, med: float, notes: list) -> None:
    """Refuse (LogError) or warn about velocities whose scale does not match the differentiated
    positions (a unit: km/h, mm/s, x2; a sign; a column mix-up): see SCALE_OK, SCALE_REFUSE.
    Where the two do not agree in shape (SHAPE_MIN) only the ratio of their RMS is checked,
    against SCALE_REFUSE."""
    if t.shape[0] < 4 or t[-1] - t[0] < 4 * VELOCITY_WINDOW_S:
        return
    scale, rms_ratio, shape = velocity_scales(t, eta, vel, body,
                                              max(VELOCITY_WINDOW_S, 4 * med))
    names = MU if body else MU_WORLD
    refuse, warn = [], []
    for j in range(4):
        shaped = abs(shape[j]) >= SHAPE_MIN          # a sign flip agrees in shape too
        r = scale[j] if shaped else rms_ratio[j]
        if np.isnan(r):
            continue
        what = "the yaw rates" if j == 3 else "the velocities"
        how = "" if shaped else " in RMS"
        msg = (f"{names[j]}: the logged velocity is{how} {r:.3g} times the derivative of the "
               f"logged {'yaw' if j == 3 else 'position'} (a clean log is within "
               f"{SCALE_OK[0]:g}-{SCALE_OK[1]:g}): " + unit_guess(r, what, yaw=j == 3))
        if not SCALE_REFUSE[0] <= r <= SCALE_REFUSE[1]:
            refuse.append(msg)
        elif shaped and not SCALE_OK[0] <= r <= SCALE_OK[1]:
            warn.append(msg)
    if not refuse and not warn:
        warn += _odd_axis(scale, shape, names)
    if refuse:
        raise LogError(f"{source}: {refuse[0]} (refused beyond {SCALE_REFUSE[0]:g}-"
                       f"{SCALE_REFUSE[1]:g}; check the units, the time column and which columns "
                       "hold positions and velocities)")
    for msg in warn:
        _note(notes, source, msg + " (the identified gains scale with it)")


def _odd_axis(scale, shape, names) -> list[str]:
    """The translational axis whose velocity scale stands apart from the others' (a column
    scaled alone, which the per-axis band can miss on a slow axis): warned when the moving,
    well-shaped axes spread by more than :data:`AXIS_SPREAD`."""
    ok = [j for j in range(3) if not np.isnan(scale[j]) and abs(shape[j]) >= SHAPE_MIN
          and scale[j] > 0]
    if len(ok) < 2:
        return []
    s = np.array([scale[j] for j in ok])
    spread = s.max() / s.min()
    if spread <= AXIS_SPREAD:
        return []
    centre = np.median(s) if len(ok) > 2 else np.sqrt(s.max() * s.min())
    k = ok[int(np.argmax(np.abs(np.log(s / centre))))]
    others = ", ".join(f"{names[j]} {scale[j]:.3g}" for j in ok if j != k)
    factor = scale[k] / np.median([scale[j] for j in ok if j != k])
    return [f"{names[k]}: the logged velocity is {scale[k]:.3g} times the derivative of the "
            f"logged position, against {others} on the other axes (clean logs spread by "
            f"{AXIS_SPREAD:g} at most): " + unit_guess(factor, f"the {names[k]} velocities")]


def _note(notes: list, source: str, text: str) -> None:
    notes.append(text)
    warnings.warn(f"{source}: {text}", DataWarning, stacklevel=3)
