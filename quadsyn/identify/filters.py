"""First-order responses discretized exactly on irregular time grids.

Everything in identification reduces to one linear ODE, y_dot = a (u - y), driven either by a
sampled signal (linear between samples: first-order hold) or by a command held between samples
and applied after a delay (zero-order hold, switching at t_k + tau). Both are solved exactly per
step and the resulting recurrence y[k+1] = e^{-a h_k} y[k] + c[k] is evaluated in closed form,
vectorized, without a Python loop.
"""

from __future__ import annotations

import numpy as np

from ..sim.rk4 import applied_index

_BLOCK = 300.0   # largest decay exponent a*(t_k - t_s) inside one block: e^300 is representable


def recurrence(decay: np.ndarray, c: np.ndarray, y0) -> np.ndarray:
    """Solve y[k+1] = exp(-decay[k]) y[k] + c[k] for all k.

    Parameters
    ----------
    decay : ndarray, shape (N-1,)
        Exponents a * h_k with non-negative real part (complex for oscillatory modes).
    c : ndarray, shape (N-1,) or (N-1, m)
        Input terms.
    y0 : float or ndarray, shape (m,)

    Returns
    -------
    ndarray, shape (N,) or (N, m)
    """
    c = np.asarray(c)
    c = c.astype(np.result_type(c, decay, float), copy=False)
    n = decay.shape[0] + 1
    L = np.concatenate([[0.0], np.cumsum(decay)])       # L_k = sum_{j<k} decay_j
    Lr = L.real                                         # complex decay: blocks by its real part
    y = np.empty((n,) + c.shape[1:], dtype=np.result_type(c, decay, y0))
    y[0] = y0
    s = 0
    while s < n - 1:
        e = int(np.searchsorted(Lr, Lr[s] + _BLOCK, side="right"))
        e = min(max(e, s + 2), n)                       # block covers y[s..e-1]
        if e == s + 2 and Lr[s + 1] - Lr[s] > _BLOCK:   # one step decays past e^-300: direct
            y[s + 1] = np.exp(-decay[s]) * y[s] + c[s]
            s += 1
            continue
        Lb = L[s:e] - L[s]
        # y_k = e^{-Lk} (y_s + sum_{s<=j<k} c_j e^{L_{j+1}})   (block-relative exponents)
        w = np.exp(Lb[1:])
        w = w.reshape(w.shape + (1,) * (c.ndim - 1))
        acc = np.cumsum(c[s:e - 1] * w, axis=0)
        scale = np.exp(-Lb[1:]).reshape(w.shape)
        y[s + 1:e] = scale * (y[s] + acc)
        s = e - 1
    return y


def filter_foh(t: np.ndarray, u: np.ndarray, rate: float, y0=0.0) -> np.ndarray:
    """Exact response of y_dot = rate (u - y) to ``u`` linear between samples.

    Per step h with a = e^{-rate h}:
    y[k+1] = a y[k] + ((1 - a)/(rate h) - a) u[k] + (1 - (1 - a)/(rate h)) u[k+1].
    This is what ``scipy.signal.lsim`` computes for rate/(s + rate) on a uniform grid.
    """
    h = np.diff(t)
    x = rate * h
    a = np.exp(-x)
    # (1 - a)/x, accurate for small x
    g = np.where(x > 1e-6, -np.expm1(-x) / np.where(x > 0, x, 1.0), 1 - x / 2)
    b0, b1 = g - a, 1.0 - g
    u = np.asarray(u, float)
    if u.ndim == 2:
        b0, b1 = b0[:, None], b1[:, None]
    return recurrence(x, b0 * u[:-1] + b1 * u[1:], y0)


def filter_zoh(t: np.ndarray, u: np.ndarray, rate, y0=0.0, delay: float = 0.0,
               u_before=None, history=None) -> np.ndarray:
    """Exact response of y_dot = rate (u(t - delay) - y) to commands held between samples.

    ``u[k]`` is sent at t[k] and held until t[k+1]; it reaches the system ``delay`` seconds
    later. ``history = (t_h, u_h)`` holds commands sent before t[0] (still in flight at t[0]);
    before the first known command arrives, ``u_before`` applies (default ``u[0]``). The step
    from t[k] to t[k+1] is split at every arrival time inside it, and for each constant piece
    [s, e] the response adds (e^{-rate (t[k+1] - e)} - e^{-rate (t[k+1] - s)}) u.
    """
    t = np.asarray(t, float)
    u = np.asarray(u, float)
    u_before = u[0] if u_before is None else u_before
    if delay == 0.0:
        x = rate * np.diff(t)
        return recurrence(x, -np.expm1(-x) * u[:-1], y0)
    g, ug = delayed_grid(t, u, delay, u_before, history)
    x = rate * np.diff(g)
    yg = recurrence(x, -np.expm1(-x).reshape((-1,) + (1,) * (u.ndim - 1)) * ug[:-1], y0)
    return yg[np.searchsorted(g, t)]


def delayed_grid(t: np.ndarray, u: np.ndarray, delay: float, u_before, history=None):
    """The output grid merged with the delayed arrival times, and the input held on it.

    Returns ``(g, ug)``: ``ug[i]`` is the command acting on [g[i], g[i+1]); the samples of ``t``
    are ``g[np.searchsorted(g, t)]``.
    """
    tc, uc = t, u
    if history is not None and len(history[0]):
        tc = np.concatenate([history[0], t])
        uc = np.concatenate([np.asarray(history[1], float), u])
    arrive = tc + delay
    arrive = arrive[(arrive > t[0]) & (arrive < t[-1])]
    g = np.union1d(t, arrive)
    idx = applied_index(tc, g, delay)
    ug = np.where((idx >= 0).reshape((-1,) + (1,) * (u.ndim - 1)), uc[np.maximum(idx, 0)],
                  u_before)
    return g, ug


def delayed_hold(t: np.ndarray, u: np.ndarray, delay: float) -> np.ndarray:
    """The delayed command as seen at the samples t[k]: u(t[k] - delay) under zero-order hold."""
    idx = applied_index(t, t, delay)
    return u[np.maximum(idx, 0)]
