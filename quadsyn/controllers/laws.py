"""The baseline control laws of the NMPC-vs-baseline paper (Drones 2023), written once.

The kinematic law (eq. 25) and its exact rate, the dynamic compensation (eq. 29-30), the
inverse-model feedforward and the Lyapunov half-space of the NMPC are pure functions that run on
numpy arrays (``lib=np``, the default: shape (..., 4), broadcasting over leading dimensions so a
controller can evaluate a law at several predicted states at once) and on CasADi symbols
(``lib=ca``: 4-vectors or sequences of 4 scalars; the result is a 4 x 1 symbol), the pattern of
:func:`quadsyn.models.velocity.inertia_matrix`. :mod:`quadsyn.controllers.step_functions` builds
the controllers' compiled steps from these same functions. Gains are the diagonals of K1..K4.
"""

from __future__ import annotations

import casadi as ca
import numpy as np


def _parts(a, lib):
    """The 4 components of a (..., 4) array or of a CasADi 4-vector / sequence."""
    if lib is np:
        a = np.asarray(a, float)
        return [a[..., i] for i in range(4)]
    return [a[i] for i in range(4)]


def _gain(K, lib):
    """Gain diagonal as 4 scalars (Python floats for CasADi, numpy scalars otherwise)."""
    K = np.broadcast_to(np.asarray(K, float), (4,))
    return K.tolist() if lib is not np else list(K)


def _join(parts, lib):
    if lib is np:
        return np.stack(np.broadcast_arrays(*parts), axis=-1)
    return ca.vertcat(*parts)


def wrap(angle, lib=np):
    """Angle to (-pi, pi]."""
    return lib.arctan2(lib.sin(angle), lib.cos(angle))


def pose_error(eta_d, eta, lib=np):
    """eta_tilde = eta_d - eta with the yaw error wrapped."""
    d, e = _parts(eta_d, lib), _parts(eta, lib)
    return _join([d[0] - e[0], d[1] - e[1], d[2] - e[2], wrap(d[3] - e[3], lib)], lib)


def _inv_jacobian(c, s, v, dx, dy):
    """J(psi)^-1 v for v = (x_dot, y_dot, z_dot, psi_dot) of the point of interest."""
    return [c * v[0] + s * v[1] + dy * v[3], -s * v[0] + c * v[1] - dx * v[3], v[2], v[3]]


def _jacobian(c, s, mu, dx, dy):
    """J(psi) mu: world-frame rates of the point of interest."""
    ul, um, un, w = mu
    return [c * ul - s * um - w * (dx * s + dy * c), s * ul + c * um + w * (dx * c - dy * s), un, w]


def inv_jacobian_apply(psi, v, dx: float, dy: float, lib=np):
    """J(psi)^-1 v (see :func:`quadsyn.models.velocity.jacobian_inverse`)."""
    return _join(_inv_jacobian(lib.cos(psi), lib.sin(psi), _parts(v, lib), dx, dy), lib)


def jacobian_apply(psi, mu, dx: float, dy: float, lib=np):
    """J(psi) mu (see :func:`quadsyn.models.velocity.jacobian`)."""
    return _join(_jacobian(lib.cos(psi), lib.sin(psi), _parts(mu, lib), dx, dy), lib)


def _kinematic(eta, eta_d, deta_d, K1, K2, lib):
    """(cos psi, sin psi, v, tanh) of eq. 25: v = eta_d_dot + K2 tanh(K2^-1 K1 eta_tilde)."""
    k1, k2 = _gain(K1, lib), _gain(K2, lib)
    err = _parts(pose_error(eta_d, eta, lib), lib)
    dd = _parts(deta_d, lib)
    psi = _parts(eta, lib)[3]
    th = [lib.tanh(k1[i] * err[i] / k2[i]) for i in range(4)]
    v = [dd[i] + k2[i] * th[i] for i in range(4)]                               # eq. 25
    return lib.cos(psi), lib.sin(psi), v, th


def kinematic_law(eta, eta_d, deta_d, K1, K2, dx: float = 0.0, dy: float = 0.0, lib=np):
    """Eq. 25: mu_c = J^-1(psi) [eta_d_dot + K2 tanh(K2^-1 K1 eta_tilde)]."""
    c, s, v, _ = _kinematic(eta, eta_d, deta_d, K1, K2, lib)
    return _join(_inv_jacobian(c, s, v, dx, dy), lib)


def kinematic_law_rate(eta, mu, eta_d, deta_d, ddeta_d, K1, K2, dx: float = 0.0,
                       dy: float = 0.0, lib=np):
    """mu_c of eq. 25 and its exact time derivative along the trajectory.

    With v = eta_d_dot + K2 tanh(K2^-1 K1 eta_tilde), mu_c = J^-1(psi) v and
    mu_c_dot = (dJ^-1/dpsi) omega v + J^-1 v_dot, where
    v_dot = eta_d_ddot + K1 sech^2(K2^-1 K1 eta_tilde) eta_tilde_dot and
    eta_tilde_dot = eta_d_dot - J(psi) mu (the kinematics with the measured velocity mu).
    """
    c, s, v, th = _kinematic(eta, eta_d, deta_d, K1, K2, lib)
    k1 = _gain(K1, lib)
    m = _parts(mu, lib)
    dd, ddd = _parts(deta_d, lib), _parts(ddeta_d, lib)
    jm = _jacobian(c, s, m, dx, dy)
    vd = [ddd[i] + k1[i] * (1.0 - th[i] * th[i]) * (dd[i] - jm[i])            # d/dt of v
          for i in range(4)]
    w = m[3]
    # dJ^-1/dt v: only the rotation block depends on psi (psi_dot = omega)
    rate = [w * (-s * v[0] + c * v[1]) + c * vd[0] + s * vd[1] + dy * vd[3],
            w * (-c * v[0] - s * v[1]) - s * vd[0] + c * vd[1] - dx * vd[3], vd[2], vd[3]]
    return _join(_inv_jacobian(c, s, v, dx, dy), lib), _join(rate, lib)


def dynamic_compensation_law(mu, mu_c, dmu_c, K3, K4, M, C, lib=np,
                             damping: str = "measured"):
    """Eq. 29-30: mu_ref = M sigma + C mu, sigma = mu_c_dot + K4 tanh(K4^-1 K3 mu_tilde).

    ``M`` and ``C`` are the diagonals (4,) of the decoupled model, applied per axis, or (numpy
    only) callables of omega returning (..., 4, 4) for a model with point-of-interest offsets
    (evaluated at the measured yaw rate). ``damping`` chooses the velocity the C term damps:
    ``"measured"`` (eq. 29-30 as printed, C mu) or ``"commanded"`` (C mu_c, as the M100 flight
    code flew it).
    """
    damped = mu if damping == "measured" else mu_c
    if callable(M):
        sigma = dmu_c + K4 * np.tanh(K3 * (mu_c - mu) / K4)
        w = mu[..., 3]
        Mw, Cw = M(w), C(w)
        return np.einsum("...ij,...j->...i", Mw, sigma) + np.einsum("...ij,...j->...i", Cw,
                                                                    damped)
    k3, k4, m, c = (_gain(g, lib) for g in (K3, K4, M, C))
    mu, mu_c, dmu_c, d = (_parts(a, lib) for a in (mu, mu_c, dmu_c, damped))
    tk = [lib.tanh(k3[j] * (mu_c[j] - mu[j]) / k4[j]) for j in range(4)]
    return _join([m[j] * (dmu_c[j] + k4[j] * tk[j]) + c[j] * d[j]               # eq. 29-30
                  for j in range(4)], lib)


def backward_difference(mu_c, mu_c_prev, period: float, started, lib=np):
    """mu_c_dot ~ (mu_c_k - mu_c_{k-1}) / T, and 0 at the first step (``started`` = 0).

    The derivative the M100 flight code fed eq. 29 instead of the exact rate: ``started`` is 1
    once a previous ``mu_c`` exists (0 right after a reset, as the flight code began with
    vcp_0 = 0); ``period`` the control period T [s].
    """
    a, b = _parts(mu_c, lib), _parts(mu_c_prev, lib)
    return _join([started * (a[j] - b[j]) / period for j in range(4)], lib)   # (mu_c - prev) / T


def feedforward(M, C, p, dp, ddp, lib=np):
    """u_ff = M mu_ff_dot + C mu_ff with mu_ff = J^-1(psi_d) eta_d_dot (decoupled model).

    mu_ff_dot = (dJ^-1/dt) eta_d_dot + J^-1 eta_d_ddot with psi_d_dot = eta_d_dot[3]; ``M``,
    ``C`` the model's diagonals.
    """
    m, c = _gain(M, lib), _gain(C, lib)
    psi = _parts(p, lib)[3]
    vx, vy, vz, w = _parts(dp, lib)
    ax, ay, az, aw = _parts(ddp, lib)
    cs, sn = lib.cos(psi), lib.sin(psi)
    mu = [cs * vx + sn * vy, -sn * vx + cs * vy, vz, w]
    dmu = [w * (-sn * vx + cs * vy) + cs * ax + sn * ay,
           w * (-cs * vx - sn * vy) - sn * ax + cs * ay, az, aw]
    return _join([m[j] * dmu[j] + c[j] * mu[j] for j in range(4)], lib)


def lyapunov_halfspace(mu, mu_c, dmu_c, K3, K4, gamma, rho: float, M, C, lib=np):
    """(a, b, u_aux): the NMPC's first input must satisfy a' u_0 <= b (decoupled model).

    With V = 1/2 sum_j Gamma_j mu_tilde_j^2 of the auxiliary dynamic compensation (mu_tilde =
    mu_c - mu), V_dot(u) = sum_j Gamma_j mu_tilde_j (mu_c_dot_j - (u_j - c_j mu_j) / m_j) =
    const + a'u, and b = (1 - rho) V_dot(u_aux) - const with
    V_dot(u_aux) = -mu_tilde' Gamma K4 tanh(K4^-1 K3 mu_tilde). Every argument holds axis j's
    value in component j (for delays: from the state predicted at t + tau_j); numpy arguments
    are (4,) here.
    """
    k3, k4, G, m, c = (_gain(g, lib) for g in (K3, K4, gamma, M, C))
    mu, mu_c, dmu_c = _parts(mu, lib), _parts(mu_c, lib), _parts(dmu_c, lib)
    a, const, vdot_aux = [], 0.0, 0.0
    for j in range(4):
        mt = mu_c[j] - mu[j]                                                  # mu_tilde_j
        a.append(-G[j] * mt / m[j])
        const = const + G[j] * mt * (dmu_c[j] + c[j] * mu[j] / m[j])
        vdot_aux = vdot_aux - G[j] * mt * k4[j] * lib.tanh(k3[j] * mt / k4[j])
    u_aux = dynamic_compensation_law(mu, mu_c, dmu_c, K3, K4, M, C, lib)
    return _join(a, lib), (1.0 - rho) * vdot_aux - const, u_aux
