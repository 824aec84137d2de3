"""Residual tests of an identified model: autocorrelation and input-residual cross-correlation.

For a free-run residual e and the command u of one axis (each log's samples, means removed,
lag products never crossing two logs), the normalised correlations at lags 0..L are::

    r_ee(k) = sum e_t e_{t+k} / sum e_t^2,   r_ue(k) = sum u_t e_{t+k} / sqrt(sum u^2 sum e^2)

A white residual uncorrelated with past input stays inside +-1.96/sqrt(N) (95 % band).
"""

from __future__ import annotations

import numpy as np

from ..models.velocity import AXES

MAX_LAG = 30


def correlations(logs, sims, max_lag: int = MAX_LAG) -> dict:
    """Per axis: lags, r_ee, r_ue and the 95 % band, pooled over ``logs``."""
    out = {}
    n = sum(log.n for log in logs)
    band = 1.96 / np.sqrt(n)
    for i, a in enumerate(AXES):
        ee, ue, e2, u2 = np.zeros(max_lag + 1), np.zeros(max_lag + 1), 0.0, 0.0
        for log, sim in zip(logs, sims):
            e = log.mu[:, i] - sim[:, i]
            e = e - e.mean()
            u = log.mu_ref[:, i] - log.mu_ref[:, i].mean()
            e2 += e @ e
            u2 += u @ u
            for k in range(min(max_lag + 1, e.shape[0])):
                ee[k] += e[:e.shape[0] - k] @ e[k:]
                ue[k] += u[:u.shape[0] - k] @ e[k:]
        r_ee = ee / e2 if e2 > 0 else ee
        r_ue = ue / np.sqrt(e2 * u2) if e2 > 0 and u2 > 0 else ue
        out[a] = {"lags": list(range(max_lag + 1)), "r_ee": r_ee.tolist(), "r_ue": r_ue.tolist(),
                  "band_95": float(band),
                  "outside_band_fraction_ee": float(np.mean(np.abs(r_ee[1:]) > band)),
                  "outside_band_fraction_ue": float(np.mean(np.abs(r_ue) > band))}
    return out
