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
MIN_DURATION_S = 5.0
GAP_WARN = 3.0      # steps longer than this many median steps are reported
GAP_REFUSE = 10.0   # ... and longer than this are refused: the hold assumption breaks across them
MAX_BAD_FRACTION = 0.2
PERIOD_RANGE_S = (1e-4, 0.5)   # plausible median sample period of a flight log [s]
MOTION_MPS = 0.1               # below this RMS speed the velocity/position check says nothing
SPEED_RATIO = (0.25, 4.0)      # RMS |d position / dt| over RMS |velocity| must lie within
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
    mu = vel if mu is not None else world_to_body(eta[:, 3], vel)
    _check_velocity(source, t, eta, mu)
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


def _check_velocity(source: str, t, eta, mu) -> None:
    """Refuse velocities that do not match the differentiated positions (units, columns)."""
    c, s = np.cos(eta[:-1, 3]), np.sin(eta[:-1, 3])
    v = 0.5 * (mu[:-1, :3] + mu[1:, :3])
    vw = np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1], v[:, 2]])
    dp = np.diff(eta[:, :3], axis=0) / np.diff(t)[:, None]
    rms_v = float(np.sqrt(np.mean(np.sum(vw ** 2, axis=1))))
    rms_dp = float(np.sqrt(np.mean(np.sum(dp ** 2, axis=1))))
    if max(rms_v, rms_dp) < MOTION_MPS:
        return
    ratio = rms_dp / max(rms_v, 1e-12)
    if not SPEED_RATIO[0] <= ratio <= SPEED_RATIO[1]:
        raise LogError(f"{source}: the differentiated positions move {ratio:.3g} times as fast "
                       f"as the logged velocities (RMS {rms_dp:.3g} vs {rms_v:.3g} m/s): check "
                       "the time unit and which columns hold positions and velocities")


def _note(notes: list, source: str, text: str) -> None:
    notes.append(text)
    warnings.warn(f"{source}: {text}", DataWarning, stacklevel=3)
