"""Delay compensation: predict the state over each axis' input delay from the commands in flight.

A command for axis j sent now reaches the vehicle tau_j later, so the law for axis j is evaluated
on the state predicted at t + tau_j and the reference at that time. Commands are sent every
``period`` seconds; those already sent are known, later ones (not yet computed) are assumed equal
to the last one sent.

For the decoupled model (offsets zero) each velocity axis is a first-order lag,
m_j mu_j_dot + c_j mu_j = u_j(t - tau_j), so mu, psi and z at any time in the prediction window are
*linear* in (mu(t), commands in flight) with coefficients fixed by the period and the delays: they
are computed once, exactly, in the constructor, and a prediction is one matrix product. x and y
follow from integrating R(psi) (u_l, u_m) by two-point Gauss-Legendre on every constant-input
piece of the window. The pieces, and which command each axis sees on them, are those of the
delayed hold (:func:`quadsyn.sim.rk4.hold_pieces`). A model with point-of-interest offsets is
coupled through omega; it is predicted by RK4 through the same hold instead (slower).
"""

from __future__ import annotations

import math

import numpy as np

from ..models.velocity import VelocityModel
from ..sim.rk4 import DelayedHold, hold_pieces, rk4_step


class DelayPredictor:
    """Predict the velocity-model state at t + tau_j for every axis j.

    Parameters
    ----------
    model : VelocityModel
    period : float
        The controller's sampling period [s]: commands were sent at t - T, t - 2T, ...
    """

    def __init__(self, model: VelocityModel, period: float):
        self.model, self.period = model, float(period)
        self.delay = np.asarray(model.delay_s, float)
        self.K = max(1, int(math.ceil(self.delay.max() / self.period)) + 1)
        # send times of the history rows, oldest first: row k was sent at -(k + 1) T
        self._times = -(np.arange(self.K)[::-1] + 1.0) * self.period
        self.linear = model.dx == 0 and model.dy == 0
        if self.linear:
            self._build_maps()

    # -- constructor math ------------------------------------------------------------------
    def _coef(self, j: int, r: np.ndarray) -> np.ndarray:
        """mu_j(r) = coef[:, 0] mu_j(0) + coef[:, 1 + k] H[k, j], r >= 0 relative to now."""
        m, c = self.model.M_diagonal[j], self.model.C_diagonal[j]
        a, g = c / m, 1.0 / c                      # mu_dot = a (u / c - mu)
        out = np.zeros((r.shape[0], self.K + 1))
        out[:, 0] = np.exp(-a * r)
        # the pieces of [0, r_max] on which axis j sees one command (row k = K - 1 - index)
        for lo, hi_piece, idx in hold_pieces(self._times, self.delay[j:j + 1], 0.0,
                                             float(r.max()) + self.period):
            hi = np.minimum(hi_piece, r)
            on = hi > lo
            # g * integral_lo^hi a e^{-a (r - q)} dq = g (e^{-a (r - hi)} - e^{-a (r - lo)})
            out[:, self.K - idx[0]] = np.where(
                on, g * (np.exp(-a * (r - np.where(on, hi, r)))
                         - np.exp(-a * (r - np.where(on, lo, r)))), 0.0)
        return out

    def _nodes(self, i: int):
        """Two-point Gauss-Legendre nodes and weights on every constant-input piece of [0, tau_i].

        Inside a piece mu and psi are smooth exponentials, so the rule is accurate to ~1e-9 m
        where a rule across the input switches would not be."""
        pieces = hold_pieces(self._times, self.delay, 0.0, self.delay[i])
        lo = np.array([p[0] for p in pieces])
        hi = np.array([p[1] for p in pieces])
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        off = half / np.sqrt(3.0)
        return np.concatenate([mid - off, mid + off]), np.concatenate([half, half])

    def _build_maps(self):
        rules = [self._nodes(i) for i in range(4)]
        n = max(r[0].shape[0] for r in rules) + 1          # + the end point tau_i
        r_all = np.zeros((4, n))
        w_all = np.zeros((4, n))                           # padded nodes carry zero weight
        for i, (r, w) in enumerate(rules):
            r_all[i, :r.shape[0]], w_all[i, :w.shape[0]] = r, w
            r_all[i, -1] = self.delay[i]
        self._weights = w_all
        # mu at the nodes of every target window: (target i, node n, axis j, K+1)
        mu_map = np.empty((4, n, 4, self.K + 1))
        psi_map = np.empty((4, n, self.K + 1))
        z_map = np.empty((4, self.K + 1))
        for i in range(4):
            fine = np.linspace(0.0, max(self.delay[i], 1e-12), 20001)
            for j in range(4):
                mu_map[i, :, j] = self._coef(j, r_all[i])
                if j in (2, 3):
                    cf = self._coef(j, fine)
                    # integral_0^r mu_j: cumulative trapezoid on a fine grid (init only)
                    cum = np.concatenate([np.zeros((1, self.K + 1)), np.cumsum(
                        0.5 * (cf[1:] + cf[:-1]) * np.diff(fine)[:, None], 0)])
                    vals = np.stack([np.interp(r_all[i], fine, cum[:, c])
                                     for c in range(self.K + 1)], axis=1)
                    if j == 3:
                        psi_map[i] = vals                  # psi(r) - psi(0)
                    else:
                        z_map[i] = vals[-1]                # z(tau_i) - z(0)
        # one dense product per prediction on Z' flattened (axis-major): rows are mu at every
        # (target, node, axis), then psi(r) - psi(0) at every (target, node), then z(tau) - z(0)
        big = np.zeros((4, n, 4, 4, self.K + 1))
        for j in range(4):
            big[:, :, j, j, :] = mu_map[:, :, j, :]
        psi_rows = np.zeros((4, n, 4, self.K + 1))
        psi_rows[:, :, 3] = psi_map
        z_rows = np.zeros((4, 4, self.K + 1))
        z_rows[:, 2] = z_map
        self._A = np.vstack([big.reshape(16 * n, -1), psi_rows.reshape(4 * n, -1),
                             z_rows.reshape(4, -1)])
        self._n = n

    def linear_map(self) -> tuple[np.ndarray, np.ndarray, int]:
        """(A, weights, n) of :meth:`predict`: v = A z with z the axis-major (mu_j(t), commands of
        axis j); v holds mu at every (target, node, axis), psi(r) - psi(0) at every (target, node)
        and z(tau) - z(0); the quadrature weights are (4, n)."""
        return self._A, self._weights, self._n

    # -- runtime ---------------------------------------------------------------------------
    def predict(self, x: np.ndarray, history: np.ndarray) -> np.ndarray:
        """States at t + tau_i, shape (4, 8), row i for axis i.

        ``history[k]`` is the command sent at t - (k+1) T (row 0 the latest), shape (K, 4).
        """
        if not self.linear:
            return self._predict_rk4(x, history)
        Z = np.empty((4, self.K + 1))                # row j: (mu_j(t), commands of axis j)
        Z[:, 0] = x[4:]
        Z[:, 1:] = history.T
        n = self._n
        v = self._A @ Z.ravel()
        mu = v[:16 * n].reshape(4, n, 4)              # (target, node, axis)
        psi = v[16 * n:20 * n].reshape(4, n) + x[3]
        # x + i y advances by the integral of e^{i psi} (u_l + i u_m)
        disp = (np.exp(1j * psi) * self._weights * (mu[..., 0] + 1j * mu[..., 1])).sum(axis=1)
        out = np.empty((4, 8))
        out[:, 0] = x[0] + disp.real
        out[:, 1] = x[1] + disp.imag
        out[:, 2] = x[2] + v[20 * n:]
        out[:, 3] = psi[:, -1]
        out[:, 4:] = mu[:, -1]
        return out

    def _predict_rk4(self, x, history):
        hold = DelayedHold(self._times, history[::-1], self.delay)
        out = np.empty((4, 8))
        order = np.argsort(self.delay)
        xs, t0 = x.copy(), 0.0
        for i in order:
            for a, b, u in hold.pieces(t0, self.delay[i]):
                xs = rk4_step(self.model.f, xs, u, b - a, max(1, int(math.ceil((b - a) / 0.01))))
            t0 = self.delay[i]
            out[i] = xs
        return out
