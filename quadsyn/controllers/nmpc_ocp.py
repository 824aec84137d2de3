"""The optimal control problem of the Lyapunov-constrained NMPC (Drones 2023, eq. 34-44).

Direct multiple shooting over the identified velocity model with RK4 between nodes. Decision
variables w = (X_0, ..., X_N, U_0, ..., U_{N-1}) with X in R^8 (eta, mu) and U = mu_ref in R^4.

Input delays are honoured exactly by augmenting the problem with the commands in flight: axis j's
command sent at time m*h reaches the vehicle tau_j later, so during interval k the input on axis j
is the command sent at floor(k - tau_j/h) (the previous one before the fraction f_j h of the
interval, the next one after). Commands sent before now are parameters (``hist``); each interval
is split where a delayed command arrives and integrated by one RK4 step per piece. The problem
stays exact for any delay, not only multiples of h.

Parameters p (in this order): x0 (8), hist (n_hist x 4, row 0 the last command sent), eta_d at the
nodes ((N+1) x 4), u_ref at the inputs (N x 4; the feedforward command or zeros), lyap_a (4).
Constraints g: X_0 = x0 and the shooting gaps (8 (N+1)), rate limits on U_k - U_{k-1} and on
U_0 - hist[0] (4 N), and the Lyapunov half-space lyap_a' U_0 <= ubg[-1] (1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..models.velocity import VelocityModel
from ..sim.rk4 import hold_pieces, rk4_step


@dataclass(frozen=True)
class OcpSpec:
    """Everything that defines the problem's structure and constant data."""

    N: int
    h: float
    Q: tuple
    R: tuple
    Q_terminal: tuple

    def n_hist(self, delay_s) -> int:
        return max(1, int(math.ceil(max(delay_s) / self.h)) + 1)


def interval_pieces(h: float, delay_s) -> tuple[list, np.ndarray]:
    """The delayed hold of one shooting interval [0, h] with commands sent every h.

    Returns (pieces, lead): ``lead[j]`` is the command axis j sees at the end of the interval
    (-n_j: sent n_j intervals earlier, n_j the whole intervals of its delay); each piece
    (start, end, lag) holds per axis the lag behind it (1: the command before, 0: that one). It
    is the same in every interval k (commands k + lead_j - lag_j). The split is
    :func:`~quadsyn.sim.rk4.hold_pieces` in units of h (commands at the integers), so a cut is
    exactly the fractional part of tau_j / h.
    """
    delay = np.asarray(delay_s, float) / h
    n = int(math.ceil(delay.max())) + 1
    times = np.arange(-n, 1.0)                            # commands sent at m h, m = -n .. 0
    pieces = [(a, b, idx - n) for a, b, idx in hold_pieces(times, delay, 0.0, 1.0)]
    lead = pieces[-1][2]
    return [(a * h, b * h, lead - m) for a, b, m in pieces], lead


def build_ocp(model: VelocityModel, spec: OcpSpec, sym=ca.SX):
    """The NLP dict {x, p, f, g} and index helpers for the controller.

    With ``sym=ca.MX`` the RK4 piece is one Function called at every piece, which keeps the
    generated C small (compiled solvers); ``ca.SX`` inlines everything (fastest in the VM).
    """
    N, h = spec.N, spec.h
    nx, nu = 8, 4
    delay = np.asarray(model.delay_s, float)
    nh = spec.n_hist(delay)
    X = sym.sym("X", nx, N + 1)
    U = sym.sym("U", nu, N)
    x0 = sym.sym("x0", nx)
    hist = sym.sym("hist", nh, nu)
    eta_d = sym.sym("eta_d", nu, N + 1)
    u_ref = sym.sym("u_ref", nu, N)
    lyap_a = sym.sym("lyap_a", nu)
    xs, us, ds = ca.SX.sym("xs", nx), ca.SX.sym("us", nu), ca.SX.sym("dt")
    f = ca.Function("f", [xs, us], [model.f_casadi(xs, us)])
    rk4 = ca.Function("rk4", [xs, us, ds], [rk4_step(f, xs, us, ds)])   # one RK4 step
    # one shooting interval: axis j holds its previous command until it is replaced
    cur, prev = ca.SX.sym("cur", nu), ca.SX.sym("prev", nu)
    xi = xs
    pieces, lead = interval_pieces(h, delay)
    for a, b, lag in pieces:
        xi = rk4(xi, ca.vertcat(*[prev[j] if lag[j] else cur[j] for j in range(nu)]), b - a)
    interval = ca.Function("interval", [xs, cur, prev], [xi])

    def command(m: int, j: int):
        """Axis j of the command sent at m*h (m < 0: history, m >= 0: decision)."""
        if m < 0:
            return hist[min(-m - 1, nh - 1), j]
        return U[j, m]

    gaps = [X[:, 0] - x0]
    for k in range(N):
        cur_k = ca.vertcat(*[command(k + int(lead[j]), j) for j in range(nu)])
        prev_k = ca.vertcat(*[command(k + int(lead[j]) - 1, j) for j in range(nu)])
        gaps.append(X[:, k + 1] - interval(X[:, k], cur_k, prev_k))
    Q, R, QN = (ca.DM(np.diag(v)) for v in (spec.Q, spec.R, spec.Q_terminal))
    cost = 0
    for k in range(N):
        e = eta_d[:, k] - X[:4, k]
        du = U[:, k] - u_ref[:, k]
        cost += ca.bilin(Q, e, e) + ca.bilin(R, du, du)         # eq. 35
    eN = eta_d[:, N] - X[:4, N]
    cost += ca.bilin(QN, eN, eN)                                # eq. 36
    rates = [U[:, 0] - hist[0, :].T] + [U[:, k] - U[:, k - 1] for k in range(1, N)]
    g = ca.vertcat(*gaps, *rates, ca.dot(lyap_a, U[:, 0]))
    w = ca.vertcat(ca.vec(X), ca.vec(U))
    p = ca.vertcat(x0, ca.vec(hist), ca.vec(eta_d), ca.vec(u_ref), lyap_a)
    layout = {"nx": nx, "nu": nu, "N": N, "n_hist": nh, "n_w": w.shape[0], "n_p": p.shape[0],
              "n_gap": nx * (N + 1), "n_rate": nu * N, "n_g": g.shape[0]}
    return {"x": w, "p": p, "f": cost, "g": g}, layout


def pack_params(x0, hist, eta_d, u_ref, lyap_a) -> np.ndarray:
    """Parameters in the order of :func:`build_ocp` (matrices column-major, as ca.vec)."""
    return np.concatenate([x0, np.asarray(hist).T.ravel(), np.asarray(eta_d).ravel(),
                           np.asarray(u_ref).ravel(), lyap_a])


def u_ref_slice(layout: dict) -> slice:
    """Where u_ref (N x 4, row-major) sits in the parameter vector of :func:`pack_params`."""
    start = layout["nx"] + layout["nu"] * (layout["n_hist"] + layout["N"] + 1)
    return slice(start, start + layout["nu"] * layout["N"])


def simulate_ocp_model(model: VelocityModel, spec: OcpSpec, x0, hist, U) -> np.ndarray:
    """The OCP's own prediction for given inputs (for checks): X (N+1, 8).

    Uses the shooting-gap expressions of :func:`build_ocp`: with the gaps zero,
    X_{k+1} = Phi_k(X_k, commands), so the nodes follow one after another.
    """
    nlp, layout = build_ocp(model, spec)
    gap = ca.Function("gap", [nlp["x"], nlp["p"]], [nlp["g"][: layout["n_gap"]]])
    Xn = np.zeros((spec.N + 1, 8))
    Xn[0] = x0
    p = pack_params(x0, hist, np.zeros((spec.N + 1, 4)), np.zeros((spec.N, 4)), np.zeros(4))
    for k in range(spec.N):
        g = np.array(gap(np.concatenate([Xn.ravel(), np.asarray(U).ravel()]), p)).ravel()
        Xn[k + 1] = Xn[k + 1] - g[8 * (k + 1): 8 * (k + 2)]     # Phi_k = X_{k+1} - gap_{k+1}
    return Xn
