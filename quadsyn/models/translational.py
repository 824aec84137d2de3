"""Thrust-propelled translational dynamics of a quadrotor (the thrust/attitude interface level).

Model (z axis pointing up, world frame)::

    xi_ddot = -g e3 + R(phi, theta, psi) (0, 0, T)'

with state ``x = (x, y, z, vx, vy, vz)`` and input ``u = (T, phi, theta)``; ``T`` is the
normalised thrust [m/s^2] (thrust divided by mass), ``phi`` roll and ``theta`` pitch [rad]; the yaw
``psi`` is a known constant. ``R`` uses the ZYX (yaw-pitch-roll) Euler convention,
``R = Rz(psi) Ry(theta) Rx(phi)``, whose third column is::

    R e3 = (c_psi s_theta c_phi + s_psi s_phi,  s_psi s_theta c_phi - c_psi s_phi,  c_theta c_phi)

The equilibrium is ``x_e = 0, u_e = (g, 0, 0)``. Linearised at hover with psi = 0:
``x_ddot = g theta, y_ddot = -g phi, z_ddot = T - g`` (the sign pattern of the slides' K_qM).

The feedback-linearisation law :func:`u_b` inverts the thrust direction: for a desired
acceleration ``v`` it returns the (T, phi, theta) with ``R (0, 0, T)' = v + g e3``, so the closed
loop is three double integrators ``q_ddot = v_q`` exactly.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

G = 9.81
STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz")
INPUT_NAMES = ("T", "phi", "theta")


def thrust_direction(phi, theta, psi, lib=np):
    """Third column of ``R = Rz(psi) Ry(theta) Rx(phi)`` (ZYX), works for numpy or casadi."""
    cph, sph = lib.cos(phi), lib.sin(phi)
    cth, sth = lib.cos(theta), lib.sin(theta)
    cps, sps = lib.cos(psi), lib.sin(psi)
    return (cps * sth * cph + sps * sph,      # R13
            sps * sth * cph - cps * sph,      # R23
            cth * cph)                         # R33


def f(x, u, psi: float = 0.0, g: float = G) -> np.ndarray:
    """Right-hand side ``dx = (v, -g e3 + R(phi, theta, psi) (0, 0, T)')`` (numpy).

    ``x`` has shape (6,) or (N, 6); ``u`` (3,) or (N, 3). Returns the same leading shape as ``x``.
    """
    x = np.asarray(x, float)
    u = np.asarray(u, float)
    T, phi, theta = u[..., 0], u[..., 1], u[..., 2]
    r13, r23, r33 = thrust_direction(phi, theta, psi)
    acc = np.stack([T * r13, T * r23, T * r33 - g], axis=-1)   # xi_ddot = -g e3 + R T e3
    return np.concatenate([x[..., 3:6], np.broadcast_to(acc, x[..., 3:6].shape)], axis=-1)


def f_casadi(x, u, psi: float = 0.0, g: float = G):
    """CasADi form of :func:`f` for one state (6,) and input (3,) (SX or MX)."""
    T, phi, theta = u[0], u[1], u[2]
    r13, r23, r33 = thrust_direction(phi, theta, psi, lib=ca)
    return ca.vertcat(x[3], x[4], x[5], T * r13, T * r23, T * r33 - g)


def u_b(v, psi: float = 0.0, g: float = G, lib=np):
    """Feedback-linearisation law: the input (T, phi, theta) giving the acceleration ``v``.

    ``w = v + g e3`` is the required thrust vector; in the yaw-rotated frame
    ``w' = Rz(psi)' w = T (s_theta c_phi, -s_phi, c_theta c_phi)``, hence
    ``T = |w|``, ``phi = asin(-w'_y / T)``, ``theta = atan2(w'_x, w'_z)``.

    ``v`` has shape (3,) or (N, 3) (numpy), or is a 3-vector casadi expression with ``lib=ca``.
    """
    if lib is ca:
        wx, wy, wz = v[0], v[1], v[2] + g
    else:
        v = np.asarray(v, float)
        wx, wy, wz = v[..., 0], v[..., 1], v[..., 2] + g
    c, s = np.cos(psi), np.sin(psi)
    wxr = c * wx + s * wy                                  # w' = Rz(psi)' w
    wyr = -s * wx + c * wy
    T = lib.sqrt(wx ** 2 + wy ** 2 + wz ** 2)              # T_b = sqrt(vx^2 + vy^2 + (vz + g)^2)
    phi = lib.arcsin(-wyr / T) if lib is np else ca.asin(-wyr / T)   # phi_b = asin(-w'_y / T)
    theta = lib.arctan2(wxr, wz) if lib is np else ca.atan2(wxr, wz)  # theta_b = atan2(w'_x, w'_z)
    if lib is ca:
        return ca.vertcat(T, phi, theta)
    return np.stack([T, phi, theta], axis=-1)


def linearisation(psi: float = 0.0, g: float = G) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of the model at hover ``x_e = 0, u_e = (g, 0, 0)`` for the given yaw."""
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    c, s = np.cos(psi), np.sin(psi)
    B = np.zeros((6, 3))
    B[5, 0] = 1.0                                   # z_ddot = dT
    B[3, 1], B[4, 1] = g * s, -g * c                # d(R e3)/dphi at hover = (s_psi, -c_psi, 0)
    B[3, 2], B[4, 2] = g * c, g * s                 # d(R e3)/dtheta at hover = (c_psi, s_psi, 0)
    return A, B


class TranslationalPlant:
    """The translational model as a simulation plant (the protocol of :mod:`quadsyn.sim`).

    Parameters
    ----------
    psi : float
        The constant yaw [rad].
    T_limit : float
        Largest normalised thrust [m/s^2]; the input bounds are ``0 <= T <= T_limit``.
    eps_c_deg : float
        Largest roll and pitch magnitude [deg].
    g : float
        Gravity [m/s^2].
    """

    name = "translational"
    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, psi: float = 0.0, T_limit: float = 2 * G, eps_c_deg: float = 10.0,
                 g: float = G):
        self.psi, self.g = float(psi), float(g)
        eps = np.radians(eps_c_deg)
        self.delay_s = np.zeros(3)
        self.u_min = np.array([0.0, -eps, -eps])
        self.u_max = np.array([float(T_limit), eps, eps])
        self.x_min = None
        self.x_max = None
        self.u_hover = np.array([self.g, 0.0, 0.0])

    def f(self, x, u) -> np.ndarray:
        return f(x, u, self.psi, self.g)

    def f_casadi(self, x, u):
        return f_casadi(x, u, self.psi, self.g)

    def pose(self, X) -> np.ndarray:
        """(x, y, z, psi) for states ``X`` of shape (N, 6)."""
        X = np.atleast_2d(np.asarray(X, float))
        return np.column_stack([X[:, :3], np.full(X.shape[0], self.psi)])
