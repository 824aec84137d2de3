"""A first guess for a cold NMPC solve: the auxiliary controller flown over the horizon.

On a cold start the real-time iteration has no previous solution to shift. The nodes repeated at
the measured state (the former guess) leave every shooting gap open and need many Gauss-Newton
iterations. Here the auxiliary dynamic-compensation law (eq. 25, 29-30 of
:mod:`quadsyn.controllers.laws`) is flown on the OCP's own model over the horizon: at node k the
law's command on X_k and the reference at node k, clipped to the rate limits and the bounds, then
X_{k+1} from the OCP's own integrator (the delayed hold split where commands arrive, one RK4 step
per piece, :func:`quadsyn.controllers.nmpc_ocp.interval_pieces`). The guess closes every gap, is
feasible for the input and rate constraints, and tracks the reference, so a few iterations
converge (measured in ``benchmarks/bench_cold_start.py``). The roll-out is one CasADi function
(the law of :mod:`quadsyn.controllers.step_functions`, the integrator of the OCP), compiled and
cached like the controller's other step functions; :class:`AuxiliaryRollout` keeps the numpy
form as the reference the tests hold it to.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..models.velocity import VelocityModel
from ..sim.rk4 import rk4_step
from .laws import dynamic_compensation_law, kinematic_law_rate
from .nmpc_ocp import interval_pieces
from .solver_cache import bind, compiled


class AuxiliaryRollout:
    """``guess(x, hist, P, dP, ddP, u_ff)`` -> (X (N+1, 8), U (N, 4)) for the OCP of step h.

    Parameters
    ----------
    model : VelocityModel (decoupled)
    h : float
        Shooting interval [s].
    N : int
    gains : tuple or None
        (K1, K2, K3, K4) of the auxiliary law; None flies the feedforward ``u_ff`` instead.
    u_min, u_max : arrays (4,)
    du_max : array (4,) or None
        Rate limit per interval.
    """

    def __init__(self, model: VelocityModel, h: float, N: int, gains, u_min, u_max,
                 du_max=None):
        self.model, self.h, self.N = model, float(h), int(N)
        self.pieces, self.lead = interval_pieces(self.h, model.delay_s)
        self.gains = None if gains is None else tuple(np.asarray(g, float) for g in gains)
        self.u_min, self.u_max = np.asarray(u_min, float), np.asarray(u_max, float)
        self.du = None if du_max is None else np.asarray(du_max, float)
        self._m, self._c = model.M_diagonal, model.C_diagonal
        self._axes = np.arange(4)

    def _law(self, x, p, dp, ddp):
        k1, k2, k3, k4 = self.gains
        eta, mu = x[:4], x[4:]
        mu_c, dmu_c = kinematic_law_rate(eta, mu, p, dp, ddp, k1, k2)           # eq. 25
        return dynamic_compensation_law(mu, mu_c, dmu_c, k3, k4, self._m, self._c)  # eq. 29-30

    def guess(self, x, hist, P, dP, ddP, u_ff):
        N, f = self.N, self.model.f
        X, U = np.zeros((N + 1, 8)), np.zeros((N, 4))
        X[0] = x
        prev = hist[0]
        for k in range(N):
            u = self._law(X[k], P[k], dP[k], ddP[k]) if self.gains is not None else u_ff[k]
            if self.du is not None:                                   # rate limits (40)
                u = np.clip(u, prev - self.du, prev + self.du)
            U[k] = prev = np.clip(u, self.u_min, self.u_max)           # bounds (41)
            xk = X[k]
            for a, b, lag in self.pieces:                             # the OCP's integrator
                idx = k + self.lead - lag                             # command per axis
                cmd = np.where(idx >= 0, U[np.maximum(idx, 0), self._axes],
                               hist[np.maximum(-idx - 1, 0), self._axes])
                xk = rk4_step(f, xk, cmd, b - a)
            X[k + 1] = xk
        return X, U


def build_rollout(model: VelocityModel, h: float, N: int, n_hist: int, gains, u_min, u_max,
                  du_max=None) -> ca.Function:
    """(x, hist, P, dP, ddP, u_ff) -> w = (X_0..X_N, U_0..U_N-1): :meth:`AuxiliaryRollout.guess`
    in CasADi symbols (hist (n_hist, 4) and P, dP, ddP (N+1, 4) row-major buffers, u_ff (N, 4))."""
    x = ca.SX.sym("x", 8)
    hist_t = ca.SX.sym("hist", 4, n_hist)
    Ps = [ca.SX.sym(s, 4, N + 1) for s in ("P", "dP", "ddP")]
    u_ff = ca.SX.sym("u_ff", 4, N)
    pieces, lead = interval_pieces(h, model.delay_s)
    lo, hi = np.asarray(u_min, float), np.asarray(u_max, float)
    f = lambda xs, us: model.f_casadi(xs, us)            # noqa: E731
    X, U = [x], []
    prev = [hist_t[j, 0] for j in range(4)]
    for k in range(N):
        xk = X[-1]
        if gains is None:
            law = u_ff[:, k]
        else:
            k1, k2, k3, k4 = (np.asarray(g, float) for g in gains)
            mc, dmc = kinematic_law_rate(xk[:4], xk[4:], *(M[:, k] for M in Ps), k1, k2,
                                         lib=ca)                                    # eq. 25
            law = dynamic_compensation_law(xk[4:], mc, dmc, k3, k4, model.M_diagonal,
                                           model.C_diagonal, ca)                    # eq. 29-30
        u = []
        for j in range(4):
            uj = law[j]
            if du_max is not None:
                uj = ca.fmin(ca.fmax(uj, prev[j] - du_max[j]), prev[j] + du_max[j])
            u.append(ca.fmin(ca.fmax(uj, lo[j]), hi[j]))
        U.append(u)
        prev = u

        def command(idx, j):
            return U[idx][j] if idx >= 0 else hist_t[j, min(-idx - 1, n_hist - 1)]
        for a, b, lag in pieces:
            cmd = ca.vertcat(*[command(k + int(lead[j]) - int(lag[j]), j) for j in range(4)])
            xk = rk4_step(f, xk, cmd, b - a)
        X.append(xk)
    w = ca.vertcat(*X, *[ca.vertcat(*u) for u in U])
    return ca.Function("aux_rollout", [x, hist_t, *Ps, u_ff], [w],
                       ["x", "hist", "P", "dP", "ddP", "u_ff"], ["w"])


class CompiledRollout:
    """:func:`build_rollout` compiled (cached) and bound to buffers; ``guess`` as above."""

    def __init__(self, model: VelocityModel, h: float, N: int, n_hist: int, gains, u_min,
                 u_max, du_max=None):
        du = None if du_max is None else np.asarray(du_max, float)
        fn = build_rollout(model, h, N, n_hist, gains, u_min, u_max, du)
        key = {"model": model.to_dict(), "h": h, "N": N, "n_hist": n_hist,
               "gains": None if gains is None else [np.asarray(g).tolist() for g in gains],
               "u": [np.asarray(u_min).tolist(), np.asarray(u_max).tolist(),
                     None if du is None else du.tolist()], "function": "aux_rollout"}
        self.N = N
        self._x, self._hist = np.zeros(8), np.zeros((n_hist, 4))
        self._P = [np.zeros((N + 1, 4)) for _ in range(3)]
        self._uff, self._w = np.zeros((N, 4)), np.zeros(8 * (N + 1) + 4 * N)
        self._call = bind(compiled(fn, key), [self._x, self._hist, *self._P, self._uff],
                          [self._w])

    def guess(self, x, hist, P, dP, ddP, u_ff):
        self._x[:] = x
        self._hist[:] = hist
        for buf, v in zip(self._P, (P, dP, ddP)):
            buf[:] = v
        self._uff[:] = u_ff
        if self._call():
            raise RuntimeError("the auxiliary roll-out failed")
        N = self.N
        return self._w[:8 * (N + 1)].reshape(N + 1, 8).copy(), \
            self._w[8 * (N + 1):].reshape(N, 4).copy()
