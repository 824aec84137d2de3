"""Fixed-step classical Runge-Kutta integration."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def rk4_step(f: Callable, x: np.ndarray, u: np.ndarray, h: float) -> np.ndarray:
    """One RK4 step of x_dot = f(x, u) with u held over the step."""
    k1 = f(x, u)
    k2 = f(x + 0.5 * h * k1, u)
    k3 = f(x + 0.5 * h * k2, u)
    k4 = f(x + h * k3, u)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)   # x+ = x + h/6 (k1 + 2k2 + 2k3 + k4)


def rk4_casadi(f: Callable, x, u, h: float, substeps: int = 1):
    """The same step on CasADi symbols, optionally split into ``substeps``."""
    hs = h / substeps
    for _ in range(substeps):
        k1 = f(x, u)
        k2 = f(x + 0.5 * hs * k1, u)
        k3 = f(x + 0.5 * hs * k2, u)
        k4 = f(x + hs * k3, u)
        x = x + (hs / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def simulate_open_loop(f: Callable, x0: np.ndarray, t: np.ndarray, u: np.ndarray,
                       delay_s: np.ndarray | None = None, substeps: int = 1,
                       history=None) -> np.ndarray:
    """Integrate x_dot = f(x, u(t - delay)) on the grid ``t`` with zero-order-hold inputs.

    ``u[k]`` is held on [t[k], t[k+1]); with a per-input ``delay_s`` the applied input switches
    at t[k] + delay_s[i], and the step is split at every switch so that each RK4 piece sees a
    constant input (the integration stays fourth order). Before the first command arrives the
    first command is applied (the log starts in steady flight); ``history = (t_h, u_h)`` adds
    commands sent before t[0].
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
            h = (b - a) / substeps
            for _ in range(substeps):
                x = rk4_step(f, x, uk, h)
        X[k + 1] = x
    return X


class DelayedHold:
    """Zero-order hold of commands sent at ``times`` and applied ``delay`` later, per input."""

    def __init__(self, times: np.ndarray, values: np.ndarray, delay: np.ndarray,
                 before: np.ndarray | None = None):
        self.times = np.asarray(times, float)
        self.values = np.asarray(values, float)
        self.delay = np.asarray(delay, float)
        self.before = self.values[0] if before is None else np.asarray(before, float)
        self._shift = np.unique(self.delay)

    def at(self, tau: float) -> np.ndarray:
        """The input applied at time ``tau`` (per input i: the last command sent by tau - d_i)."""
        idx = np.searchsorted(self.times, tau - self.delay + 1e-12, side="right") - 1
        out = self.values[np.maximum(idx, 0), np.arange(self.delay.shape[0])]
        return np.where(idx >= 0, out, self.before)

    def pieces(self, a: float, b: float):
        """Split [a, b] where the applied input changes; yield (start, end, input)."""
        cuts = [a, b]
        for d in self._shift:
            lo, hi = np.searchsorted(self.times, [a - d + 1e-12, b - d - 1e-12])
            cuts.extend(self.times[lo:hi] + d)
        cuts = np.unique(cuts)
        for s, e in zip(cuts[:-1], cuts[1:]):
            if e - s > 1e-12:
                yield s, e, self.at(0.5 * (s + e))
