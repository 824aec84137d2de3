"""Per-step functions of the velocity-level controllers, in CasADi symbols.

A controller step of the paper's laws is a few hundred scalar operations: the state predicted
over each axis' delay, the kinematic law (eq. 25) and its exact rate, the dynamic compensation
(eq. 29-30), and for the NMPC the Lyapunov half-space, the feedforward commands and the OCP's
parameter vector. In numpy these are dozens of small array operations per step; here each
controller builds them once as one CasADi Function on fixed buffers, so a step is one call
(``x, hist, P, dP, ddP`` in, its outputs in preallocated arrays). The baseline controllers run
it in CasADi's virtual machine (a few microseconds, nothing to compile); the NMPC compiles its
step data with the rest of its solver (:mod:`quadsyn.controllers.solver_cache`). The numpy laws
of :mod:`quadsyn.controllers.laws` and :func:`~quadsyn.controllers.lyapunov_nmpc.feedforward`
stay as the readable reference the tests hold these functions to.

The reference samples ``P, dP, ddP`` are (n_t x 4) row-major buffers, one row per time: for the
baselines the 4 times t + tau_j; for the NMPC (:func:`sample_times`) the N + 1 nodes, the 4 N
input arrival times (node k, axis j: t + k h + tau_j) and the 4 times t + tau_j. ``hist`` is the
(rows x 4) row-major buffer of the commands sent, row 0 the latest. Decoupled models only
(point-of-interest offsets zero); controllers of coupled models keep their numpy path.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..models.velocity import VelocityModel
from .delay import DelayPredictor


def sample_times(node_dt: np.ndarray, input_dt: np.ndarray, delay: np.ndarray) -> np.ndarray:
    """Offsets from t of every reference sample the step needs, in the function's order."""
    return np.concatenate([node_dt, input_dt.ravel(), delay])


def _predict(pred: DelayPredictor | None, x, hist):
    """Symbolic :meth:`DelayPredictor.predict`: rows j = the state at t + tau_j."""
    if pred is None:
        return [x] * 4
    A, weights, n = pred.linear_map()
    z = ca.vertcat(*[ca.vertcat(x[4 + j], *[hist[k, j] for k in range(pred.K)])
                     for j in range(4)])
    v = ca.mtimes(ca.DM(A), z)                           # one linear map (delay.py)
    out = []
    for i in range(4):
        re = im = 0
        for node in range(n):
            wgt = float(weights[i, node])
            psi = v[16 * n + i * n + node] + x[3]
            mu = v[i * n * 4 + node * 4: i * n * 4 + node * 4 + 2]
            if wgt:
                # x + i y advances by the integral of e^{i psi} (u_l + i u_m)
                re += wgt * (ca.cos(psi) * mu[0] - ca.sin(psi) * mu[1])
                im += wgt * (ca.sin(psi) * mu[0] + ca.cos(psi) * mu[1])
        last = i * n * 4 + (n - 1) * 4
        out.append(ca.vertcat(x[0] + re, x[1] + im, x[2] + v[20 * n + i],
                              v[16 * n + i * n + n - 1] + x[3], v[last: last + 4]))
    return out


def _feedforward_axis(m, c, j, p, dp, ddp):
    """Axis j of :func:`~quadsyn.controllers.lyapunov_nmpc.feedforward` at one sample."""
    psi, w = p[3], dp[3]
    cs, sn = ca.cos(psi), ca.sin(psi)
    vx, vy, ax, ay = dp[0], dp[1], ddp[0], ddp[1]
    if j == 0:
        mu, dmu = cs * vx + sn * vy, w * (-sn * vx + cs * vy) + cs * ax + sn * ay
    elif j == 1:
        mu, dmu = -sn * vx + cs * vy, w * (-cs * vx - sn * vy) - sn * ax + cs * ay
    else:
        mu, dmu = dp[j], ddp[j]
    return m[j] * dmu + c[j] * mu                         # M mu_ff_dot + C mu_ff


def kinematic_axis(j, xj, d, dd, ddd, k1, k2):
    """(mu_c_j, mu_c_dot_j, mu_j): axis j of eq. 25 and its exact rate on the state xj.

    v = eta_d_dot + K2 tanh(K2^-1 K1 eta_tilde), mu_c = J^-1(psi) v, and mu_c_dot by the chain
    rule with eta_tilde_dot = eta_d_dot - J(psi) mu (``ddd`` = eta_d_ddot).
    """
    psi, w = xj[3], xj[7]
    cs, sn = ca.cos(psi), ca.sin(psi)
    ul, um, un = xj[4], xj[5], xj[6]
    e = d[3] - psi
    err = (d[0] - xj[0], d[1] - xj[1], d[2] - xj[2], ca.atan2(ca.sin(e), ca.cos(e)))
    rate = (dd[0] - (cs * ul - sn * um), dd[1] - (sn * ul + cs * um), dd[2] - un, dd[3] - w)
    th = [ca.tanh(k1[i] * err[i] / k2[i]) for i in range(4)]
    v = [dd[i] + k2[i] * th[i] for i in range(4)]                           # eq. 25
    vd = [ddd[i] + k1[i] * (1 - th[i] ** 2) * rate[i] for i in range(4)]
    if j == 0:
        return cs * v[0] + sn * v[1], w * (-sn * v[0] + cs * v[1]) + cs * vd[0] + sn * vd[1], ul
    if j == 1:
        return -sn * v[0] + cs * v[1], w * (-cs * v[0] - sn * v[1]) - sn * vd[0] + cs * vd[1], um
    return v[j], vd[j], (un if j == 2 else w)


def dynamic_axis(j, mc, dmc, mu, k3, k4, m, c):
    """(u_j, tanh_j): axis j of eq. 29-30, M sigma + C mu with
    sigma = mu_c_dot + K4 tanh(K4^-1 K3 mu_tilde), and that tanh."""
    tk = ca.tanh(k3[j] * (mc - mu) / k4[j])
    return m[j] * (dmc + k4[j] * tk) + c[j] * mu, tk


def _diagonals(model: VelocityModel):
    """The decoupled model's M and C diagonals (p1, p3, p5, p8 and p9, p11, p13, p18)."""
    return model.params[[0, 2, 4, 7]].tolist(), model.params[[8, 10, 12, 17]].tolist()


def _lyapunov(X, P, dP, ddP, m, c, gains, rho):
    """(a, b, u_aux) of :meth:`LyapunovNMPC._lyapunov`, axis j on the prediction X[j]."""
    k1, k2, k3, k4, G = gains
    a, u_aux = [], []
    const = vdot_aux = 0
    for j in range(4):
        mc, dmc, mu = kinematic_axis(j, X[j], P[j], dP[j], ddP[j], k1, k2)
        mt = mc - mu                                                       # mu_tilde_j
        u_j, tk = dynamic_axis(j, mc, dmc, mu, k3, k4, m, c)
        u_aux.append(u_j)
        a.append(-G[j] * mt / m[j])                    # V_dot(u) = const + a'u
        const += G[j] * mt * (dmc + c[j] * mu / m[j])
        vdot_aux -= G[j] * mt * k4[j] * tk
    b = (1 - rho) * vdot_aux - const
    return ca.vertcat(*a), b, ca.vertcat(*u_aux)


def build_baseline_step(model: VelocityModel, predictor: DelayPredictor | None, n_rows: int,
                        K1, K2, K3=None, K4=None) -> ca.Function:
    """(x, hist, P, dP, ddP) -> u: the kinematic law (K3 = K4 = None) or the dynamic
    compensation, axis j evaluated on the state predicted at t + tau_j (row j of P, dP, ddP)."""
    x = ca.SX.sym("x", 8)
    hist_t = ca.SX.sym("hist", 4, n_rows)
    Ps = [ca.SX.sym(s, 4, 4) for s in ("P", "dP", "ddP")]
    X = _predict(predictor, x, hist_t.T)
    m, c = _diagonals(model)
    k1, k2 = np.asarray(K1, float).tolist(), np.asarray(K2, float).tolist()
    if K3 is not None:
        k3, k4 = np.asarray(K3, float).tolist(), np.asarray(K4, float).tolist()
    u = []
    for j in range(4):
        mc, dmc, mu = kinematic_axis(j, X[j], *(M[:, j] for M in Ps), k1, k2)
        u.append(mc if K3 is None else dynamic_axis(j, mc, dmc, mu, k3, k4, m, c)[0])
    return ca.Function("baseline_step", [x, hist_t, *Ps], [ca.vertcat(*u)],
                       ["x", "hist", "P", "dP", "ddP"], ["u"])


def build_step_data(model: VelocityModel, predictor: DelayPredictor | None, *, N: int,
                    n_hist: int, n_rows: int, input_cost: str, lyapunov: tuple | None,
                    rho: float, name: str = "lyapunov_step") -> ca.Function:
    """The step-data function (x, hist, P, dP, ddP) -> (params, b, u_aux, a); see the module."""
    nt = N + 1 + 4 * N + 4
    x = ca.SX.sym("x", 8)
    hist_t = ca.SX.sym("hist", 4, n_rows)           # row-major (n_rows, 4) buffer = (4, n_rows)
    hist = hist_t.T
    Ps = [ca.SX.sym(s, 4, nt) for s in ("P", "dP", "ddP")]
    col = lambda M, i: M[:, i]                       # noqa: E731  sample i as a 4-vector
    m, c = _diagonals(model)
    if input_cost == "feedforward":
        u_ref = [_feedforward_axis(m, c, j, *(col(M, N + 1 + 4 * k + j) for M in Ps))
                 for k in range(N) for j in range(4)]
    else:
        u_ref = [0] * (4 * N)
    if lyapunov is not None:
        X = _predict(predictor, x, hist)
        tau = [col(M, 5 * N + 1 + j) for M in Ps for j in range(4)]     # t + tau_j
        a, b, u_aux = _lyapunov(X, tau[0:4], tau[4:8], tau[8:12], m, c, lyapunov, rho)
    else:
        a, b, u_aux = ca.SX.zeros(4), ca.SX(0), ca.SX.zeros(4)
    params = ca.vertcat(x, ca.vec(hist[:n_hist, :]), ca.vec(Ps[0][:, :N + 1]),
                        ca.vertcat(*u_ref), a)
    return ca.Function(name, [x, hist_t, *Ps], [params, b, u_aux, a],
                       ["x", "hist", "P", "dP", "ddP"], ["params", "b", "u_aux", "a"])
