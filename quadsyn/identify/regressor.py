"""The filtered regression of eq. 20: Omega = Phi pi, one block of rows per velocity axis.

Both sides of mu_ref(t - tau) = M mu_dot + C mu are passed through lambda/(s + lambda) with zero
initial state. The filtered derivative needs no numerical differentiation:
F[x_dot] = lambda (x - F[x]) - lambda x(0) e^{-lambda t} (exact: the last term is the initial-value
transient of s lambda/(s + lambda)). The measured signals are filtered with first-order hold, the
commands with their delayed zero-order hold, each exactly on the log's own time grid.

Terms of M mu_dot that are products, omega * omega_dot, are exact derivatives, d(omega^2/2)/dt, and
use the same identity; the two cross products omega * u_l_dot and omega * u_m_dot (row 4, offsets
only) are not: their derivative factor is taken from a filter ten times faster (documented
approximation, zero whenever dx = dy = 0).
"""

from __future__ import annotations

import numpy as np

from ..logs.flightlog import FlightLog
from .filters import filter_foh, filter_zoh

# row of eq. 20 -> parameters in it (1-based numbers)
ROW_PARAMS = ((1, 2, 9, 10), (3, 4, 11, 12), (5, 13), (6, 7, 8, 14, 15, 16, 17, 18))


def filtered_derivative(t, x, lam):
    """F[x_dot] = lambda (x - F[x]) - lambda x(0) e^{-lambda t}, exact for x linear between
    samples."""
    return lam * (x - filter_foh(t, x, lam)) - lam * np.exp(-lam * t) * x[0]


def filtered_commands(log: FlightLog, lam: float, delay_s) -> np.ndarray:
    """F[mu_ref(t - tau)] per axis, shape (N, 4)."""
    return np.column_stack([filter_zoh(log.t, log.mu_ref[:, i], lam, delay=float(delay_s[i]))
                            for i in range(4)])


def regressors(log: FlightLog, lam: float, dx: float, dy: float, structure: str):
    """Filtered regressor columns for each row of eq. 20.

    Returns
    -------
    list of ndarray
        ``Phi[i]`` has shape (N, len(params of row i)), columns in the order of
        ``ROW_PARAMS[i]`` (``velocity.DIAGONAL_PAIRS[i]`` for ``structure='diagonal'``).
    """
    t, mu = log.t, log.mu
    ul, um, un, w = mu.T
    F = lambda x: filter_foh(t, x, lam)             # noqa: E731
    D = lambda x: filtered_derivative(t, x, lam)    # noqa: E731
    if structure == "diagonal":
        return [np.column_stack([D(mu[:, i]), F(mu[:, i])]) for i in range(4)]
    fast = 10.0 * lam
    dot_fast = lambda x: fast * (x - filter_foh(t, x, fast)) - fast * np.exp(-fast * t) * x[0]  # noqa: E731
    ww = 0.5 * w * w
    rows = [
        # mu_ref_l = p1 ul' + p2 dx w w' + p9 ul + p10 dx w^2
        [D(ul), dx * D(ww), F(ul), dx * F(w * w)],
        # mu_ref_m = p3 um' + p4 dy w w' + p11 um + p12 dy w^2
        [D(um), dy * D(ww), F(um), dy * F(w * w)],
        # mu_ref_n = p5 un' + p13 un
        [D(un), F(un)],
        # omega_ref = p6 dx w ul' + p7 dy w um' + p8 w' + p14 dy w^2 ul + p15 dx w^2 um
        #             + (p16 dx^2 + p17 dy^2) w^3 + p18 w
        [dx * F(w * dot_fast(ul)), dy * F(w * dot_fast(um)), D(w), dy * F(w * w * ul),
         dx * F(w * w * um), dx * dx * F(w ** 3), dy * dy * F(w ** 3), F(w)],
    ]
    return [np.column_stack(r) for r in rows]
