"""The kinematic and dynamic-compensation steps vectorized over draws.

:class:`BatchBaseline` holds one command history per draw and computes the step of
:class:`quadsyn.controllers.baseline.KinematicController` or
:class:`~quadsyn.controllers.baseline.DynamicCompensationController` for any subset of draws at
once: the delay prediction of :meth:`quadsyn.controllers.delay.DelayPredictor.predict` (one
matrix product for the subset), then the laws of :mod:`quadsyn.controllers.laws` (``lib=np``,
broadcast over draws), axis j on the state predicted at t + tau_j. These are the expressions the
one-draw CasADi step is built from, so a draw's commands agree with it to rounding.
:func:`batchable` says which controllers have this form (decoupled models; a model with
point-of-interest offsets keeps the one-at-a-time path).
"""

from __future__ import annotations

import numpy as np

from .baseline import DynamicCompensationController, KinematicController
from .laws import backward_difference, dynamic_compensation_law, kinematic_law_rate

_DIAG = np.arange(4)


def batchable(controller) -> bool:
    """Whether :class:`BatchBaseline` computes ``controller``'s steps: a kinematic or
    dynamic-compensation controller on a decoupled model (its compiled step exists)."""
    return (type(controller) in (KinematicController, DynamicCompensationController)
            and controller.step_function is not None)


class BatchBaseline:
    """The steps of ``controller`` for ``n_draws`` draws, each with its own history.

    Parameters
    ----------
    controller : KinematicController or DynamicCompensationController
        The built controller (its gains, model, period and delay prediction are read).
    n_draws : int
        Draws in the batch.
    """

    def __init__(self, controller, n_draws: int):
        if not batchable(controller):
            raise ValueError(f"{controller.name}: no batched step for this controller")
        c = controller
        self.name, self.period, self.tau = c.name, c.period, c.tau
        self.K1, self.K2 = c.K1, c.K2
        self.dynamic = isinstance(c, DynamicCompensationController)
        if self.dynamic:
            self.K3, self.K4, self.damping = c.K3, c.K4, c.damping
            self.M, self.C = np.asarray(c._M, float), np.asarray(c._C, float)
            self.backward = c._backward
        self.predictor = c.predictor
        self.history = np.zeros((n_draws, c.history.shape[0], 4))
        self.mu_c_prev = np.zeros((n_draws, 4))
        self.started = np.zeros(n_draws)
        if self.predictor is not None:
            self._maps(*self.predictor.linear_map())

    def _maps(self, A: np.ndarray, weights: np.ndarray, n: int) -> None:
        """The rows of DelayPredictor's linear map a prediction reads, per block of z.

        Only the quadrature nodes with a weight enter the x-y displacement (a node of zero
        weight adds an exact zero in DelayPredictor.predict), and every row of the map reads
        one axis' block of z (mu_j(t) and axis j's commands), so the prediction is four small
        products instead of one mostly-zero one."""
        K1 = A.shape[1] // 4
        self._targets = [np.flatnonzero(weights[i]) for i in range(4)]
        node_i = np.concatenate([np.full(t.shape[0], i) for i, t in enumerate(self._targets)])
        node_n = np.concatenate(self._targets)
        self._wts = weights[node_i, node_n]
        self._starts = np.concatenate([[0], np.cumsum([t.shape[0] for t in self._targets])[:-1]])
        rows = {                                           # named rows of v = A z
            "mu0": node_i * n * 4 + node_n * 4, "mu1": node_i * n * 4 + node_n * 4 + 1,
            "psi": 16 * n + node_i * n + node_n,
            "psi_end": 16 * n + np.arange(4) * n + n - 1,
            "mu_end": (np.arange(4)[:, None] * n * 4 + (n - 1) * 4 + np.arange(4)).ravel(),
            "z": 20 * n + np.arange(4)}
        self._rows = rows
        allrows = np.concatenate(list(rows.values()))
        block = np.full(allrows.shape[0], -1)
        for j in range(4):
            on = np.any(A[allrows][:, j * K1:(j + 1) * K1] != 0, axis=1)
            off = np.any(np.delete(A[allrows], np.s_[j * K1:(j + 1) * K1], axis=1) != 0,
                         axis=1)
            block[on & ~off] = j
        block[~np.any(A[allrows] != 0, axis=1)] = 0        # an all-zero row: any block
        self._blocked = bool(np.all(block >= 0))
        self._A_rows = A[allrows]
        self._split = np.cumsum([len(v) for v in rows.values()])[:-1]
        if self._blocked:
            self._blocks = [(j, np.flatnonzero(block == j),
                             np.ascontiguousarray(A[allrows[block == j], j * K1:(j + 1) * K1].T))
                            for j in range(4)]
        self._n_rows = allrows.shape[0]

    def _predict(self, x: np.ndarray, hist: np.ndarray) -> np.ndarray:
        """(n, 4, 8): row i the state predicted at t + tau_i (DelayPredictor.predict)."""
        n_d = x.shape[0]
        if self.predictor is None:
            return np.repeat(x[:, None, :], 4, axis=1)
        Z = np.empty((n_d, 4, hist.shape[1] + 1))          # row j: (mu_j(t), axis j's commands)
        Z[:, :, 0] = x[:, 4:]
        Z[:, :, 1:] = hist.transpose(0, 2, 1)
        if self._blocked:
            v = np.empty((n_d, self._n_rows))
            for j, cols, Aj in self._blocks:
                v[:, cols] = Z[:, j] @ Aj
        else:
            v = Z.reshape(n_d, -1) @ self._A_rows.T
        mu0, mu1, psi, psi_end, mu_end, dz = np.split(v, self._split, axis=1)
        psi = psi + x[:, 3, None]
        c, s = np.cos(psi), np.sin(psi)
        wc, ws = self._wts * c, self._wts * s              # e^{i psi} w, as numpy multiplies it
        re = np.add.reduceat(wc * mu0 - ws * mu1, self._starts, axis=1)
        im = np.add.reduceat(wc * mu1 + ws * mu0, self._starts, axis=1)
        out = np.empty((n_d, 4, 8))
        out[:, :, 0] = x[:, 0, None] + re
        out[:, :, 1] = x[:, 1, None] + im
        out[:, :, 2] = x[:, 2, None] + dz
        out[:, :, 3] = psi_end + x[:, 3, None]
        out[:, :, 4:] = mu_end.reshape(n_d, 4, 4)
        return out

    def step(self, rows: np.ndarray, t: np.ndarray, y: np.ndarray, reference) -> np.ndarray:
        """Commands (n, 4) of the draws ``rows`` at times ``t`` (n,) seeing ``y`` (n, 8)."""
        n = rows.shape[0]
        X = self._predict(y, self.history[rows])                    # (n, 4 targets, 8)
        p, dp, ddp = reference.eval((t[:, None] + self.tau).ravel())
        p, dp, ddp = (a.reshape(n, 4, 4) for a in (p, dp, ddp))    # (n, time j, axis)
        mc, dmc = kinematic_law_rate(X[..., :4], X[..., 4:], p, dp, ddp, self.K1, self.K2)
        mu = X[:, _DIAG, 4 + _DIAG]
        mu_c, dmu_c = mc[:, _DIAG, _DIAG], dmc[:, _DIAG, _DIAG]    # axis j from row j
        if not self.dynamic:
            u = mu_c
        else:
            if self.backward:
                dmu_c = backward_difference(mu_c, self.mu_c_prev[rows], self.period,
                                            self.started[rows])
                self.mu_c_prev[rows] = mu_c
                self.started[rows] = 1.0
            u = dynamic_compensation_law(mu, mu_c, dmu_c, self.K3, self.K4, self.M, self.C,
                                         damping=self.damping)
        h = self.history
        if h.shape[1] > 1:
            h[rows, 1:] = h[rows, :-1]
        h[rows, 0] = u
        return u
