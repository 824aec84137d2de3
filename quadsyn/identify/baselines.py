"""Black-box baselines shown beside every identified model.

* ARX(2, 2) per axis: y[k] = a1 y[k-1] + a2 y[k-2] + b1 u[k-1] + b2 u[k-2], fitted by least squares
  on the one-step-ahead equation error (as SysIdentPy does), pooled over the training logs
  (no regressor row crosses from one log into the next), simulated free-running on each log
  from its first two measured samples, on the sample index (ARX knows no time grid);
* "response = command": the measured velocity predicted by the command itself, mu = mu_ref.
"""

from __future__ import annotations

import numpy as np

from ..logs.flightlog import FlightLog
from .freerun import fit_metrics

NA = NB = 2


def _rows(y: np.ndarray, u: np.ndarray):
    k0, n = max(NA, NB), y.shape[0]
    Phi = np.column_stack([y[k0 - i:n - i] for i in range(1, NA + 1)]
                          + [u[k0 - i:n - i] for i in range(1, NB + 1)])
    return Phi, y[k0:]


def arx_fit(logs: list[FlightLog], axis: int) -> np.ndarray:
    """(a1, a2, b1, b2) of ARX(2, 2) for one axis by least squares."""
    rows = [_rows(log.mu[:, axis], log.mu_ref[:, axis]) for log in logs]
    Phi = np.vstack([r[0] for r in rows])
    return np.linalg.lstsq(Phi, np.concatenate([r[1] for r in rows]), rcond=None)[0]


def arx_free_run(theta: np.ndarray, log: FlightLog, axis: int) -> np.ndarray:
    """The ARX model driven by the log's commands alone, from its first two measured samples."""
    from scipy.signal import lfilter, lfiltic  # here: scipy.signal costs ~1 s to import
    a1, a2, b1, b2 = theta
    y, u = log.mu[:, axis], log.mu_ref[:, axis]
    out = y.copy()
    # y[k] - a1 y[k-1] - a2 y[k-2] = b1 u[k-1] + b2 u[k-2] for k >= 2, with y[0], y[1] measured
    zi_y = np.array([y[1], y[0]])
    zi_u = np.array([u[1], u[0]])
    zi = lfiltic([0.0, b1, b2], [1.0, -a1, -a2], zi_y, zi_u)
    out[2:] = lfilter([0.0, b1, b2], [1.0, -a1, -a2], u[2:], zi=zi)[0]
    return out


def baselines(train: list[FlightLog], val: list[FlightLog]) -> dict:
    """Both baselines' free-run metrics on the training and validation logs."""
    theta = [arx_fit(train, i) for i in range(4)]
    out = {"arx22": {"method": "ARX(2, 2) per axis, least squares on the one-step equation "
                               "error, free run on the sample index",
                     "params": {a: dict(zip(("a1", "a2", "b1", "b2"), map(float, th)))
                                for a, th in zip(("u_l", "u_m", "u_n", "omega"), theta)}},
           "command": {"method": "response = command (mu = mu_ref)"}}
    for part, logs in (("train", train), ("validation", val)):
        if not logs:
            continue
        sims = [np.column_stack([arx_free_run(theta[i], log, i) for i in range(4)])
                for log in logs]
        out["arx22"][part] = fit_metrics(np.vstack([g.mu for g in logs]), np.vstack(sims))
        out["command"][part] = fit_metrics(np.vstack([g.mu for g in logs]),
                                           np.vstack([g.mu_ref for g in logs]))
    return out
