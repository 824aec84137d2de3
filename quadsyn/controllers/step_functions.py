"""The compiled per-step functions of the velocity-level controllers: prediction + law on buffers.

A controller step is a few hundred scalar operations: the state predicted over each axis' delay
(:class:`~quadsyn.controllers.delay.DelayPredictor`'s linear map), the kinematic law (eq. 25) and
its exact rate, the dynamic compensation (eq. 29-30), and for the NMPC the Lyapunov half-space,
the feedforward commands and the OCP's parameter vector. The laws are those of
:mod:`quadsyn.controllers.laws` evaluated with ``lib=ca``; this module only assembles them, axis
j on the state predicted at t + tau_j, into one CasADi Function on fixed buffers, so a step is one
call (``x, hist, P, dP, ddP`` in, its outputs in preallocated arrays). The baseline controllers run
it in CasADi's virtual machine (a few microseconds, nothing to compile); the NMPC compiles its
step data with the rest of its solver (:mod:`quadsyn.controllers.solver_cache`).

The reference samples ``P, dP, ddP`` are (n_t x 4) row-major buffers, one row per time: for the
baselines the 4 times t + tau_j; for the NMPC (:func:`sample_times`) the N + 1 nodes, the 4 N
input arrival times (node k, axis j: t + k h + tau_j) and the 4 times t + tau_j. ``hist`` is the
(rows x 4) row-major buffer of the commands sent, row 0 the latest. Decoupled models only
(point-of-interest offsets zero); controllers of coupled models run the numpy laws.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..models.velocity import VelocityModel
from .delay import DelayPredictor
from .laws import (
    backward_difference,
    dynamic_compensation_law,
    feedforward,
    kinematic_law_rate,
    lyapunov_halfspace,
)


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


def _diagonal(rows, i0: int):
    """Component j of row j: axis j's value from its own prediction."""
    return [rows[j][i0 + j] for j in range(4)]


def _laws_on_predictions(X, Ps, K1, K2):
    """mu, mu_c, mu_c_dot per axis j: eq. 25 on the state X[j] predicted at t + tau_j and the
    reference samples at that time (column j of P, dP, ddP), component j kept."""
    mc, dmc = zip(*[kinematic_law_rate(X[j][:4], X[j][4:], *(M[:, j] for M in Ps), K1, K2,
                                       lib=ca) for j in range(4)])
    return _diagonal(X, 4), _diagonal(mc, 0), _diagonal(dmc, 0)


def build_baseline_step(model: VelocityModel, predictor: DelayPredictor | None, n_rows: int,
                        K1, K2, K3=None, K4=None, *, damping: str = "measured", M=None, C=None,
                        command_derivative: str = "exact",
                        period: float | None = None) -> ca.Function:
    """(x, hist, P, dP, ddP) -> u: the kinematic law (K3 = K4 = None) or the dynamic
    compensation, axis j evaluated on the state predicted at t + tau_j (row j of P, dP, ddP).

    The dynamic compensation's options (:class:`quadsyn.controllers.baseline.DynamicSpec`):
    ``damping`` (``measured``: C mu; ``commanded``: C mu_c), ``M``/``C`` the diagonals the law
    uses (default: the model's), ``command_derivative`` (``exact``: the chain rule;
    ``backward_difference``: (mu_c - mu_c_prev) / ``period``). With the backward difference the
    function takes two more inputs, ``mu_c_prev`` (4: the mu_c of the previous step) and
    ``started`` (1: 0 at the first step after a reset, when the derivative is 0), and returns
    ``mu_c`` (4) beside ``u`` for the caller to keep.
    """
    x = ca.SX.sym("x", 8)
    hist_t = ca.SX.sym("hist", 4, n_rows)
    Ps = [ca.SX.sym(s, 4, 4) for s in ("P", "dP", "ddP")]
    mu, mc, dmc = _laws_on_predictions(_predict(predictor, x, hist_t.T), Ps, K1, K2)
    ins, names_in = [x, hist_t, *Ps], ["x", "hist", "P", "dP", "ddP"]
    outs, names_out = [], ["u"]
    if K3 is None:
        u = ca.vertcat(*mc)
    else:
        m = model.M_diagonal if M is None else np.asarray(M, float)
        c = model.C_diagonal if C is None else np.asarray(C, float)
        if command_derivative == "backward_difference":
            prev, started = ca.SX.sym("mu_c_prev", 4), ca.SX.sym("started", 1)
            dmc = backward_difference(ca.vertcat(*mc), prev, float(period), started, ca)
            ins, names_in = ins + [prev, started], names_in + ["mu_c_prev", "started"]
            outs, names_out = [ca.vertcat(*mc)], names_out + ["mu_c"]
        u = dynamic_compensation_law(mu, mc, dmc, K3, K4, m, c, ca, damping=damping)
    return ca.Function("baseline_step", ins, [u, *outs], names_in, names_out)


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
    m, c = model.M_diagonal, model.C_diagonal
    if input_cost == "feedforward":
        # input k, axis j: the feedforward at its arrival t + k h + tau_j
        u_ref = [feedforward(m, c, *(col(M, N + 1 + 4 * k + j) for M in Ps), lib=ca)[j]
                 for k in range(N) for j in range(4)]
    else:
        u_ref = [0] * (4 * N)
    if lyapunov is not None:
        k1, k2, k3, k4, G = lyapunov
        tau = [M[:, 5 * N + 1:5 * N + 5] for M in Ps]                    # t + tau_j
        mu, mc, dmc = _laws_on_predictions(_predict(predictor, x, hist), tau, k1, k2)
        a, b, u_aux = lyapunov_halfspace(mu, mc, dmc, k3, k4, G, rho, m, c, lib=ca)
    else:
        a, b, u_aux = ca.SX.zeros(4), ca.SX(0), ca.SX.zeros(4)
    params = ca.vertcat(x, ca.vec(hist[:n_hist, :]), ca.vec(Ps[0][:, :N + 1]),
                        ca.vertcat(*u_ref), a)
    return ca.Function(name, [x, hist_t, *Ps], [params, b, u_aux, a],
                       ["x", "hist", "P", "dP", "ddP"], ["params", "b", "u_aux", "a"])
