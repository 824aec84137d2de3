"""The per-step data of the Lyapunov NMPC as one compiled function.

Every control step needs, before the QP: the state predicted over each axis' delay, the
Lyapunov half-space a' u_0 <= b with the auxiliary input u_aux (eq. 29-30 on the predicted state),
the feedforward commands at the inputs' arrival times, and the OCP's parameter vector. In Python
these are some sixty small numpy operations; here they are one CasADi function of the state, the
commands sent and the reference samples, generated as C and compiled once
(:mod:`quadsyn.controllers.solver_cache`). :meth:`LyapunovNMPC._lyapunov` and
:func:`~quadsyn.controllers.lyapunov_nmpc.feedforward` stay as the readable reference the tests
compare this function with.

Inputs: x (8), hist (Kh x 4, row 0 the last command; as a row-major buffer), and the reference
p, dp, ddp at ``times(...)``: the N + 1 nodes, the 4 N input arrival times (node k, axis j:
t + k h + tau_j) and the 4 delays (t + tau_j), each a (n_t x 4) row-major buffer.
Outputs: the OCP parameters (:func:`~quadsyn.controllers.nmpc_ocp.pack_params` order), b, u_aux, a.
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
    K, n = pred.K, pred._n
    z = ca.vertcat(*[ca.vertcat(x[4 + j], *[hist[k, j] for k in range(K)]) for j in range(4)])
    v = ca.mtimes(ca.DM(pred._A), z)                     # one linear map (delay.py)
    out = []
    for i in range(4):
        re = im = 0
        for node in range(n):
            wgt = float(pred._weights[i, node])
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


def _lyapunov(X, P, dP, ddP, m, c, gains, rho):
    """(a, b, u_aux) of :meth:`LyapunovNMPC._lyapunov`, axis j on the prediction X[j]."""
    k1, k2, k3, k4, G = gains
    a, u_aux = [], []
    const = vdot_aux = 0
    for j in range(4):
        xj, d, dd, ddd = X[j], P[j], dP[j], ddP[j]
        psi, w = xj[3], xj[7]
        cs, sn = ca.cos(psi), ca.sin(psi)
        ul, um, un = xj[4], xj[5], xj[6]
        e = d[3] - psi
        err = (d[0] - xj[0], d[1] - xj[1], d[2] - xj[2], ca.atan2(ca.sin(e), ca.cos(e)))
        rate = (dd[0] - (cs * ul - sn * um), dd[1] - (sn * ul + cs * um), dd[2] - un, dd[3] - w)
        th = [ca.tanh(k1[i] * err[i] / k2[i]) for i in range(4)]
        v = [dd[i] + k2[i] * th[i] for i in range(4)]                       # eq. 25
        vd = [ddd[i] + k1[i] * (1 - th[i] ** 2) * rate[i] for i in range(4)]
        if j == 0:
            mc, dmc, mu = cs * v[0] + sn * v[1], w * (-sn * v[0] + cs * v[1]) + cs * vd[0] \
                + sn * vd[1], ul
        elif j == 1:
            mc, dmc, mu = -sn * v[0] + cs * v[1], w * (-cs * v[0] - sn * v[1]) - sn * vd[0] \
                + cs * vd[1], um
        elif j == 2:
            mc, dmc, mu = v[2], vd[2], un
        else:
            mc, dmc, mu = v[3], vd[3], w
        mt = mc - mu                                                       # mu_tilde_j
        tk = ca.tanh(k3[j] * mt / k4[j])
        u_aux.append(m[j] * (dmc + k4[j] * tk) + c[j] * mu)                # eq. 29-30
        a.append(-G[j] * mt / m[j])                    # V_dot(u) = const + a'u
        const += G[j] * mt * (dmc + c[j] * mu / m[j])
        vdot_aux -= G[j] * mt * k4[j] * tk
    b = (1 - rho) * vdot_aux - const
    return ca.vertcat(*a), b, ca.vertcat(*u_aux)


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
    m = model.params[[0, 2, 4, 7]].tolist()
    c = model.params[[8, 10, 12, 17]].tolist()
    if input_cost == "feedforward":
        u_ref = [_feedforward_axis(m, c, j, *(col(M, N + 1 + 4 * k + j) for M in Ps))
                 for k in range(N) for j in range(4)]
    else:
        u_ref = [0] * (4 * N)
    if lyapunov is not None:
        X = _predict(predictor, x, hist)
        tau = [col(M, 5 * N + 1 + j) if predictor is not None else col(M, 0)
               for M in Ps for j in range(4)]
        a, b, u_aux = _lyapunov(X, tau[0:4], tau[4:8], tau[8:12], m, c, lyapunov, rho)
    else:
        a, b, u_aux = ca.SX.zeros(4), ca.SX(0), ca.SX.zeros(4)
    params = ca.vertcat(x, ca.vec(hist[:n_hist, :]), ca.vec(Ps[0][:, :N + 1]),
                        ca.vertcat(*u_ref), a)
    return ca.Function(name, [x, hist_t, *Ps], [params, b, u_aux, a],
                       ["x", "hist", "P", "dP", "ddP"], ["params", "b", "u_aux", "a"])
