"""Detecting logs flown under feedback, whose commands react to the vehicle's own errors.

Under feedback the command is correlated with the disturbances the loop rejects, so a fit that
treats the command as an exogenous input biases delays and gains. A log is taken as closed loop
when it carries a desired trajectory (x_d, y_d, z_d, psi_d), and the evidence is quantified per
axis as the correlation between the command and the tracking error one sample earlier, both in
the body frame: e_b = Rz(psi)' (p_d - p) for x, y, z and psi_d - psi for yaw.
"""

from __future__ import annotations

import numpy as np

from ..logs.flightlog import FlightLog
from ..models.velocity import AXES

CORRELATION_LIMIT = 0.3


def tracking_error_correlation(log: FlightLog) -> dict | None:
    """Per axis corr(mu_ref[k], e_b[k-1]), or None without a desired trajectory."""
    if log.desired is None:
        return None
    err = log.desired - log.eta
    c, s = np.cos(log.eta[:, 3]), np.sin(log.eta[:, 3])
    eb = np.column_stack([c * err[:, 0] + s * err[:, 1], -s * err[:, 0] + c * err[:, 1],
                          err[:, 2], err[:, 3]])
    out = {}
    for i, a in enumerate(AXES):
        u, e = log.mu_ref[1:, i], eb[:-1, i]
        ok = np.std(u) > 0 and np.std(e) > 0
        out[a] = float(np.corrcoef(u, e)[0, 1]) if ok else 0.0
    return out


def detect(logs: list[FlightLog]) -> list[dict]:
    """One finding per training log flown under feedback, with its message."""
    found = []
    for log in logs:
        corr = tracking_error_correlation(log)
        if corr is None:
            continue
        strong = [a for a, r in corr.items() if abs(r) > CORRELATION_LIMIT]
        msg = (f"{log.source}: flown under feedback (it carries a desired trajectory; command "
               f"vs. past tracking error correlation "
               f"{', '.join(f'{a} {r:+.2f}' for a, r in corr.items())}): the commands react to "
               "the disturbances the loop rejects, so the delay and gain estimates from this log "
               "are biased")
        found.append({"log": log.source, "correlation": corr, "axes_above_limit": strong,
                      "message": msg})
    return found
