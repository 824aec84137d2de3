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
            self._A, self._w, self._n = self.predictor.linear_map()

    def _predict(self, x: np.ndarray, hist: np.ndarray) -> np.ndarray:
        """(n, 4, 8): row i the state predicted at t + tau_i (DelayPredictor.predict)."""
        n_d, K = x.shape[0], hist.shape[1]
        if self.predictor is None:
            return np.repeat(x[:, None, :], 4, axis=1)
        Z = np.empty((n_d, 4, K + 1))
        Z[:, :, 0] = x[:, 4:]
        Z[:, :, 1:] = hist.transpose(0, 2, 1)
        n = self._n
        v = Z.reshape(n_d, -1) @ self._A.T
        mu = v[:, :16 * n].reshape(n_d, 4, n, 4)
        psi = v[:, 16 * n:20 * n].reshape(n_d, 4, n) + x[:, 3, None, None]
        disp = (np.exp(1j * psi) * self._w * (mu[..., 0] + 1j * mu[..., 1])).sum(axis=2)
        out = np.empty((n_d, 4, 8))
        out[:, :, 0] = x[:, 0, None] + disp.real
        out[:, :, 1] = x[:, 1, None] + disp.imag
        out[:, :, 2] = x[:, 2, None] + v[:, 20 * n:]
        out[:, :, 3] = psi[:, :, -1]
        out[:, :, 4:] = mu[:, :, -1]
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
