"""Noisy measurements and the Kalman filter of :mod:`quadsyn.sim.sensors`, vectorized over draws.

A draw's :class:`~quadsyn.sim.sensors.NoisySensor` takes ``standard_normal(8)`` from its own
stream at every control call; :func:`sensor_noise` draws a draw's calls at once (the same
numbers: a Generator fills an array element after element), so call m of draw b reads row m.
The Kalman gain of a time-invariant filter started from the same covariance depends on the
number of updates only, never on the data: :class:`BatchKalman` runs the one-draw filterpy
filter once for the gains and applies update m of every draw with gain m.
"""

from __future__ import annotations

import numpy as np

from .sensors import KalmanEstimator, NoisySensor


def sensor_noise(rng: np.random.Generator, n_calls: int) -> np.ndarray:
    """(n_calls, 8): the standard normals a NoisySensor draws over ``n_calls`` calls."""
    return rng.standard_normal((n_calls, 8))


def kalman_gains(estimator: KalmanEstimator, n_calls: int) -> np.ndarray:
    """(n, 8, 8): the gain of update m (m >= 1; row 0 unused: the first call initializes),
    from filterpy itself; the rows stop where the Riccati recursion reaches its fixed point
    exactly (every later gain is the last row)."""
    from copy import deepcopy
    kf = deepcopy(estimator.kf)
    kf.x, kf.P = np.zeros(8), estimator._P0.copy()
    gains, P = [np.zeros((8, 8))], None
    while len(gains) < max(n_calls, 2):
        kf.predict()
        kf.update(np.zeros(8))
        if P is not None and np.array_equal(kf.K, gains[-1]) and np.array_equal(kf.P, P):
            break
        gains.append(kf.K.copy())
        P = kf.P.copy()
    return np.array(gains)


class BatchKalman:
    """:class:`KalmanEstimator` for many draws, each at its own update count.

    Parameters
    ----------
    estimator : KalmanEstimator
        The one-draw filter (its F, Q, R and initial covariance).
    n_draws : int
        Draws in the batch.
    n_calls : int
        Calls per draw at most (the gains are computed for them).
    """

    def __init__(self, estimator: KalmanEstimator, n_draws: int, n_calls: int):
        self.F = estimator.kf.F
        self.x = np.zeros((n_draws, 8))
        self.gains = kalman_gains(estimator, n_calls)

    def __call__(self, rows: np.ndarray, m: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Estimates (n, 8) of the draws ``rows`` at their call ``m`` (n,) from ``y`` (n, 8)."""
        c, s = np.cos(y[:, 3]), np.sin(y[:, 3])
        v0, v1 = c * y[:, 4] - s * y[:, 5], s * y[:, 4] + c * y[:, 5]   # body_to_world
        z = np.stack([y[:, 0], v0, y[:, 1], v1, y[:, 2], y[:, 6], y[:, 3], y[:, 7]], axis=1)
        x = self.x[rows]
        new = m == 0
        if not new.all():
            K = self.gains
            Km = K[np.minimum(m, K.shape[0] - 1)]
            xp = x @ self.F.T                              # x = F x
            xu = xp + np.einsum("nij,nj->ni", Km, z - xp)  # x += K (z - H x), H = I
            x = np.where(new[:, None], z, xu)
        else:
            x = z.copy()
        self.x[rows] = x
        pose = x[:, [0, 2, 4, 6]]
        c, s = np.cos(pose[:, 3]), np.sin(pose[:, 3])
        return np.concatenate([pose, np.stack([c * x[:, 1] + s * x[:, 3],
                                               -s * x[:, 1] + c * x[:, 3],
                                               x[:, 5], x[:, 7]], axis=1)], axis=1)


class BatchSensor:
    """White noise (pre-drawn per draw) then optionally the Kalman filter, for many draws.

    Parameters
    ----------
    std : ndarray (8,)
        The noise's standard deviations (:attr:`NoisySensor.std`).
    noise : ndarray (n_draws, n_calls, 8)
        Each draw's standard normals (:func:`sensor_noise`).
    kalman : BatchKalman or None
        The filter after the noise.
    """

    def __init__(self, std: np.ndarray, noise: np.ndarray, kalman: BatchKalman | None):
        self.std, self.noise, self.kalman = std, noise, kalman

    def __call__(self, rows: np.ndarray, m: np.ndarray, y: np.ndarray) -> np.ndarray:
        """What draws ``rows`` report at their call ``m`` (n,) for the true view ``y`` (n, 8)."""
        y = y + self.std * self.noise[rows, m]
        return y if self.kalman is None else self.kalman(rows, m, y)


def batch_sensor(sensors: list, noise: np.ndarray) -> BatchSensor | None:
    """The :class:`BatchSensor` of the draws' one-draw sensors (all alike), or None when the
    draws have none; ValueError for a sensor it does not model."""
    from .perturbations import _Chain
    s0 = sensors[0]
    if s0 is None:
        return None
    noisy, est = (s0.noisy, s0.estimator) if isinstance(s0, _Chain) else (s0, None)
    if type(noisy) is not NoisySensor or (est is not None and type(est) is not KalmanEstimator):
        raise ValueError("no batched form of this sensor")
    kalman = BatchKalman(est, len(sensors), noise.shape[1]) if est is not None else None
    return BatchSensor(noisy.std, noise, kalman)
