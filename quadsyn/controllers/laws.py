"""The baseline control laws of the NMPC-vs-baseline paper (Drones 2023), as pure functions.

All functions broadcast over leading dimensions (shape (..., 4)), so a controller can evaluate
a law at several predicted states at once. Gains are the diagonals of K1..K4.
"""

from __future__ import annotations

import numpy as np


def wrap(angle):
    """Angle to (-pi, pi]."""
    return np.arctan2(np.sin(angle), np.cos(angle))


def pose_error(eta_d, eta):
    """eta_tilde = eta_d - eta with the yaw error wrapped."""
    e = np.asarray(eta_d, float) - np.asarray(eta, float)
    e[..., 3] = wrap(e[..., 3])
    return e


def inv_jacobian_apply(psi, v, dx: float, dy: float):
    """J(psi)^-1 v for v = (x_dot, y_dot, z_dot, psi_dot) of the point of interest."""
    c, s = np.cos(psi), np.sin(psi)
    vx, vy, vz, vp = v[..., 0], v[..., 1], v[..., 2], v[..., 3]
    return np.stack([c * vx + s * vy + dy * vp, -s * vx + c * vy - dx * vp, vz, vp], axis=-1)


def jacobian_apply(psi, mu, dx: float, dy: float):
    """J(psi) mu: world-frame rates of the point of interest."""
    c, s = np.cos(psi), np.sin(psi)
    ul, um, un, w = mu[..., 0], mu[..., 1], mu[..., 2], mu[..., 3]
    return np.stack([c * ul - s * um - w * (dx * s + dy * c),
                     s * ul + c * um + w * (dx * c - dy * s), un, w], axis=-1)


def kinematic_law(eta, eta_d, deta_d, K1, K2, dx: float = 0.0, dy: float = 0.0):
    """Eq. 25: mu_c = J^-1(psi) [eta_d_dot + K2 tanh(K2^-1 K1 eta_tilde)]."""
    e = pose_error(eta_d, eta)
    v = deta_d + K2 * np.tanh(K1 * e / K2)
    return inv_jacobian_apply(eta[..., 3], v, dx, dy)


def kinematic_law_rate(eta, mu, eta_d, deta_d, ddeta_d, K1, K2, dx: float = 0.0,
                       dy: float = 0.0):
    """mu_c of eq. 25 and its exact time derivative along the trajectory.

    With v = eta_d_dot + K2 tanh(K2^-1 K1 eta_tilde), mu_c = J^-1(psi) v and
    mu_c_dot = (dJ^-1/dpsi) omega v + J^-1 v_dot, where
    v_dot = eta_d_ddot + K1 sech^2(K2^-1 K1 eta_tilde) eta_tilde_dot and
    eta_tilde_dot = eta_d_dot - J(psi) mu (the kinematics with the measured velocity mu).
    """
    e = pose_error(eta_d, eta)
    arg = K1 * e / K2
    th = np.tanh(arg)
    v = deta_d + K2 * th
    psi = eta[..., 3]
    mu_c = inv_jacobian_apply(psi, v, dx, dy)
    e_dot = deta_d - jacobian_apply(psi, mu, dx, dy)
    v_dot = ddeta_d + K1 * (1.0 - th * th) * e_dot          # d/dt K2 tanh(K1 e / K2)
    c, s = np.cos(psi), np.sin(psi)
    w = mu[..., 3]
    # dJ^-1/dt v: only the rotation block depends on psi
    rot_dot = np.stack([w * (-s * v[..., 0] + c * v[..., 1]), w * (-c * v[..., 0] - s * v[..., 1]),
                        np.zeros_like(w), np.zeros_like(w)], axis=-1)
    return mu_c, rot_dot + inv_jacobian_apply(psi, v_dot, dx, dy)


def dynamic_compensation_law(mu, mu_c, dmu_c, K3, K4, M, C):
    """Eq. 29-30: mu_ref = M sigma + C mu, sigma = mu_c_dot + K4 tanh(K4^-1 K3 mu_tilde).

    ``M`` and ``C`` are callables of (omega) returning (..., 4, 4) or, for the decoupled model,
    arrays of diagonals (4,) applied elementwise.
    """
    sigma = dmu_c + K4 * np.tanh(K3 * (mu_c - mu) / K4)
    if callable(M):
        w = mu[..., 3]
        Mw, Cw = M(w), C(w)
        return np.einsum("...ij,...j->...i", Mw, sigma) + np.einsum("...ij,...j->...i", Cw, mu)
    return M * sigma + C * mu
