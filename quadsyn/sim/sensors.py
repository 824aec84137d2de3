"""What the controller sees: noisy measurements of the pose and velocity, optionally filtered.

The velocity-level controllers read x = (x, y, z, psi, u_l, u_m, u_n, omega): the pose in the
world frame and the velocity in the body frame. :class:`NoisySensor` adds seeded white noise
(position, yaw, velocity; velocity noise in the body frame, as a flight controller's estimate
reports it). :class:`KalmanEstimator` is a filterpy Kalman filter between that measurement and
the controller: per world axis (x, y, z, psi) a constant-velocity model driven by white
acceleration noise of standard deviation ``accel_std`` (the discrete white-noise acceleration
model, Bar-Shalom eq. 6.3.2-4), measuring the position and the velocity rotated into the world
frame with the measured yaw.
"""

from __future__ import annotations

import numpy as np
from filterpy.common import Q_discrete_white_noise
from filterpy.kalman import KalmanFilter


def body_to_world(psi: float, mu: np.ndarray) -> np.ndarray:
    """(u_l, u_m, u_n, omega) -> (vx, vy, vz, psi_rate) for a yaw ``psi``."""
    c, s = np.cos(psi), np.sin(psi)
    return np.array([c * mu[0] - s * mu[1], s * mu[0] + c * mu[1], mu[2], mu[3]])


def world_to_body(psi: float, v: np.ndarray) -> np.ndarray:
    c, s = np.cos(psi), np.sin(psi)
    return np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2], v[3]])


class NoisySensor:
    """x + white noise of standard deviation position [m], yaw [rad], body velocity [m/s] and
    yaw rate [rad/s] (default: the velocity's figure)."""

    def __init__(self, position_std: float, yaw_std: float, velocity_std: float,
                 rng: np.random.Generator, yaw_rate_std: float | None = None):
        rate = velocity_std if yaw_rate_std is None else yaw_rate_std
        self.std = np.array([position_std] * 3 + [yaw_std] + [velocity_std] * 3 + [rate])
        self.rng = rng

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return x + self.std * self.rng.standard_normal(x.shape[0])


class KalmanEstimator:
    """A constant-velocity Kalman filter per world axis, run at the controller's period."""

    def __init__(self, period: float, position_std: float, yaw_std: float, velocity_std: float,
                 accel_std: float = 1.0, yaw_rate_std: float | None = None):
        self.period = float(period)
        kf = KalmanFilter(dim_x=8, dim_z=8)
        F1 = np.array([[1.0, period], [0.0, 1.0]])
        q = Q_discrete_white_noise(2, dt=period, var=accel_std ** 2)
        kf.F = np.zeros((8, 8))
        kf.Q = np.zeros((8, 8))
        for j in range(4):                           # state (p_j, v_j) at rows 2j, 2j + 1
            idx = np.ix_([2 * j, 2 * j + 1], [2 * j, 2 * j + 1])
            kf.F[idx] = F1
            kf.Q[idx] = q
        kf.H = np.eye(8)
        r_pos = [max(position_std, 1e-6)] * 3 + [max(yaw_std, 1e-6)]
        rate = velocity_std if yaw_rate_std is None else yaw_rate_std
        r_vel = [max(velocity_std, 1e-6)] * 3 + [max(rate, 1e-6)]
        kf.R = np.diag(np.array(r_pos + r_vel)[[0, 4, 1, 5, 2, 6, 3, 7]] ** 2)
        self.kf = kf
        self._P0 = np.diag(np.diag(kf.R))
        self._started = False

    def reset(self) -> None:
        self._started = False

    def _z(self, y: np.ndarray) -> np.ndarray:
        v = body_to_world(y[3], y[4:])
        return np.array([y[0], v[0], y[1], v[1], y[2], v[2], y[3], v[3]])

    def __call__(self, y: np.ndarray) -> np.ndarray:
        """The estimate of x from the measurement ``y`` (same layout as x)."""
        z = self._z(y)
        kf = self.kf
        if not self._started:                        # initialise on the first measurement
            kf.x, kf.P = z.copy(), self._P0.copy()
            self._started = True
        else:
            kf.predict()                             # x = F x, P = F P F' + Q
            kf.update(z)                             # K = P H'(H P H' + R)^-1, x += K (z - H x)
        e = kf.x
        pose = e[[0, 2, 4, 6]]
        return np.concatenate([pose, world_to_body(pose[3], e[[1, 3, 5, 7]])])


class DriftingSensor:
    """The identified sensing errors of a velocity-level view (model.yaml ``sensing:``).

    At each call (one per control period ``h``) the pose reads p + n + b, with n white of std
    ``white_std`` and b a drift whose rate is a sum of first-order Gauss-Markov processes,
    advanced exactly: r+ = a r + sigma sqrt(1 - a^2) w, a = e^{-h/T}, then b+ = b + h r
    (eq. S2 of :mod:`quadsyn.identify.spectral`); the body velocity reads mu + white noise.
    b starts at 0 (a log's local frame is set at its first sample), r stationary. The drift's
    power is scaled per draw by a flight factor (``flight_log_std``, the predictive t of
    :func:`quadsyn.identify.spectral.flight_z`; one draw shared by the axes), the
    flight-to-flight spread of its intensity.
    """

    def __init__(self, block: dict, period: float, rng: np.random.Generator):
        from ..identify.spectral import flight_factor, flight_z
        self.h, self.rng = float(period), rng
        pos = block["position"]
        z = flight_z(int(block.get("flights", 1)), rng)   # one flight: one z for the axes
        names = ("x", "y", "z", "psi")
        self.white = np.array([float(pos[a]["white_std"]) for a in names])
        scale = [np.sqrt(flight_factor(float(pos[a].get("flight_log_std", 0.0)), z))
                 for a in names]
        comps = [(j, scale[j] * float(c["sigma"]), float(c["tau_c_s"]))
                 for j, a in enumerate(names) for c in pos[a]["drift_rate"]]
        self.axis = np.array([c[0] for c in comps], int)
        self.sigma = np.array([c[1] for c in comps])
        self.a = np.exp(-self.h / np.array([c[2] for c in comps]))
        vel = block["velocity_std"]
        self.vel = np.array([float(vel[a]) for a in ("u_l", "u_m", "u_n", "omega")])
        taus = np.array([c[2] for c in comps])
        if not all(np.all(np.isfinite(v)) and np.all(np.asarray(v) >= 0)
                   for v in (self.white, self.sigma, self.vel, scale)) or np.any(taus <= 0):
            raise ValueError("sensing: stds and sigmas should be finite and >= 0, tau_c_s > 0")
        self.reset()

    def reset(self) -> None:
        self.b = np.zeros(4)
        self.r = self.sigma * self.rng.standard_normal(self.sigma.shape[0])

    def __call__(self, y: np.ndarray) -> np.ndarray:
        w = self.rng.standard_normal(self.sigma.shape[0] + 8)
        out = np.array(y, float)
        out[:4] += self.b + self.white * w[:4]
        out[4:8] += self.vel * w[4:8]
        self.b += self.h * np.bincount(self.axis, self.r, minlength=4)          # b+ = b + h r
        self.r = self.a * self.r + self.sigma * np.sqrt(1 - self.a ** 2) * w[8:]
        return out
