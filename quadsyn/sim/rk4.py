"""Fixed-step classical Runge-Kutta integration and the delayed zero-order hold.

The one RK4 step of the project (:func:`rk4_step`) uses only ``+`` and ``*`` on the values of
``f``, so the same function integrates numpy arrays (the simulator, identification, the
certificates) and CasADi symbols (the shooting maps of the OCPs): there is no ``lib`` argument
because nothing in it differs between the two.

The delayed hold: a command sent at ``times[m]`` is held until the next one and reaches input i
``delay[i]`` seconds later. :func:`applied_index` says which command an input sees at a time;
:func:`hold_pieces`, a pure function of the send times and the delays, splits an interval where
any applied input changes and says on each piece which command every input sees. The numpy
:class:`DelayedHold` (simulator, open-loop runs), the OCP (:mod:`quadsyn.controllers.nmpc_ocp`,
which knows at build time where in each shooting interval each command arrives) and the delay
predictor (:mod:`quadsyn.controllers.delay`) all consume these pieces, so every RK4 piece sees a
constant input and the integration stays fourth order across the switches.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

EPS_T = 1e-12   # [s]: arrivals closer than this to an interval's ends do not split it


def rk4_step(f: Callable, x, u, h, substeps: int = 1):
    """``substeps`` RK4 steps of x_dot = f(x, u) over h with u held (numpy or CasADi).

    Parameters
    ----------
    f : callable
        f(x, u) -> x_dot, on numpy arrays or CasADi symbols (``u`` may be None for an
        autonomous f).
    x, u
        State and the input held over the step (arrays or symbols).
    h : float or CasADi symbol
        Length of the whole step [s].
    substeps : int
        Number of equal RK4 steps h / substeps.
    """
    hs = h if substeps == 1 else h / substeps
    for _ in range(substeps):
        k1 = f(x, u)
        k2 = f(x + 0.5 * hs * k1, u)
        k3 = f(x + 0.5 * hs * k2, u)
        k4 = f(x + hs * k3, u)
        x = x + (hs / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)   # x+ = x + h/6 (k1 + 2k2 + 2k3 + k4)
    return x


def applied_index(times: np.ndarray, tau, delay) -> np.ndarray:
    """Index of the command each input sees at ``tau``: per input i the last one sent by
    tau - delay[i] (-1 before the first). ``tau`` may be an array (then delay a scalar)."""
    return np.searchsorted(times, tau - delay + EPS_T, side="right") - 1


def hold_pieces(times: np.ndarray, delay, a: float, b: float) -> list:
    """Split [a, b] where an applied input changes: [(start, end, command index per input)].

    Parameters
    ----------
    times : ndarray, shape (n,)
        Send times of the commands, increasing.
    delay : array_like, shape (m,)
        Per-input delay [s].
    a, b : float
        The interval.

    Returns
    -------
    list of (float, float, ndarray of int, shape (m,))
        Pieces in order; index -1 means the input still sees what was applied before the first
        command. Pieces shorter than ``EPS_T`` are dropped.
    """
    times = np.asarray(times, float)
    delay = np.asarray(delay, float)
    cuts = [a, b]
    for d in np.unique(delay):
        lo, hi = np.searchsorted(times, [a - d + EPS_T, b - d - EPS_T])
        cuts.extend(times[lo:hi] + d)                     # arrivals inside (a, b)
    cuts = np.unique(cuts)
    return [(s, e, applied_index(times, 0.5 * (s + e), delay))
            for s, e in zip(cuts[:-1], cuts[1:]) if e - s > EPS_T]


class DelayedHold:
    """Zero-order hold of commands sent at ``times`` and applied ``delay`` later, per input."""

    def __init__(self, times: np.ndarray, values: np.ndarray, delay: np.ndarray,
                 before: np.ndarray | None = None):
        self.times = np.asarray(times, float)
        self.values = np.asarray(values, float)
        self.delay = np.asarray(delay, float)
        self.before = self.values[0] if before is None else np.asarray(before, float)
        self._inputs = np.arange(self.delay.shape[0])

    def value(self, idx: np.ndarray) -> np.ndarray:
        """The input made of command ``idx[i]`` on input i (``before`` where idx < 0)."""
        out = self.values[np.maximum(idx, 0), self._inputs]
        return np.where(idx >= 0, out, self.before)

    def at(self, tau: float) -> np.ndarray:
        """The input applied at time ``tau``."""
        return self.value(applied_index(self.times, tau, self.delay))

    def pieces(self, a: float, b: float):
        """Split [a, b] where the applied input changes; yield (start, end, input)."""
        for s, e, idx in hold_pieces(self.times, self.delay, a, b):
            yield s, e, self.value(idx)


def simulate_open_loop(f: Callable, x0: np.ndarray, t: np.ndarray, u: np.ndarray,
                       delay_s: np.ndarray | None = None, substeps: int = 1,
                       history=None) -> np.ndarray:
    """Integrate x_dot = f(x, u(t - delay)) on the grid ``t`` with zero-order-hold inputs.

    ``u[k]`` is held on [t[k], t[k+1]); with a per-input ``delay_s`` the applied input switches
    at t[k] + delay_s[i], and the step is split at every switch (:func:`hold_pieces`). Before the
    first command arrives the first command is applied (the log starts in steady flight);
    ``history = (t_h, u_h)`` adds commands sent before t[0].
    """
    t = np.asarray(t, float)
    u = np.asarray(u, float)
    x = np.asarray(x0, float).copy()
    X = np.empty((t.shape[0], x.shape[0]))
    X[0] = x
    delay = np.zeros(u.shape[1]) if delay_s is None else np.asarray(delay_s, float)
    if history is not None and len(history[0]):
        hold = DelayedHold(np.concatenate([history[0], t]), np.vstack([history[1], u]), delay,
                           before=history[1][0])
    else:
        hold = DelayedHold(t, u, delay)
    for k in range(t.shape[0] - 1):
        for a, b, uk in hold.pieces(t[k], t[k + 1]):
            x = rk4_step(f, x, uk, b - a, substeps)
        X[k + 1] = x
    return X
