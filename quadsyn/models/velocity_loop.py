"""The 12-state rigid body behind an inner velocity loop: the high-fidelity velocity-level plant.

A DJI SDK or PX4 offboard velocity mode takes body-frame velocity and yaw-rate commands
μ_ref = (u_l, u_m, u_n, ω)_ref and closes its own loops around the rigid body of
:mod:`quadsyn.models.rigid_body`; quadsyn's velocity-level controllers are validated against it
so that the plant can disagree with the identified first-order model they were designed on.

The inner loops run in continuous time (a flight controller at several hundred hertz):

    e = μ_ref[:3] - v_h,      v_h = Rz(-ψ) v           (heading-frame velocity error)
    a_h = K_v e + K_i ξ,      ξ' = e  (clamped)         (velocity PI -> acceleration)
    f_h = a_h + g e3 + D v_rel / m                      (thrust vector, drag feed-forward 0)
    φ_d = asin(-f_y / |f|),   θ_d = atan2(f_x, f_z)     (attitude that points the thrust)
    F   = m |f_h|                                       (collective thrust)
    M_φ = J_x (ω_n² (φ_d - φ) - 2 ζ ω_n p), same for θ  (attitude PD, second order)
    M_ψ = J_z K_r (ω_ref - ψ')                          (yaw-rate P)
    u   = clip(T^-1 (F, M_φ, M_θ, M_ψ), u_min, u_max)   (motor mixing and saturation)
    u_a' = (u - u_a) / τ_m                              (optional first-order motor lag)

Wind enters through linear drag on the rigid body, m v' = R e3 F - m g e3 - D (v - w); the wind
``w`` is the disturbance input ``d`` of :meth:`VelocityLoopPlant.f` (world frame, [m/s]).
The controller sees :meth:`observe`: (x, y, z, ψ, u_l, u_m, u_n, ω) with ω = ψ'.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import rigid_body as rb
from .velocity import INPUT_NAMES

M100 = rb.M100       # the M100-class airframe (its sources are stated in rigid_body)


@dataclass(frozen=True)
class InnerLoop:
    """Gains of the inner loops (defaults tuned so the velocity response resembles an M100's)."""

    k_v: tuple = (4.0, 4.0, 3.0)          # velocity P [1/s] (l, m, n)
    k_i: tuple = (1.0, 1.0, 1.0)          # velocity I [1/s^2]
    xi_max: float = 2.0                   # integrator clamp [m/s * s]
    att_wn: float = 14.0                  # attitude natural frequency [rad/s]
    att_zeta: float = 0.8
    k_r: float = 6.0                      # yaw-rate P [1/s]
    tilt_max: float = np.deg2rad(35.0)    # [rad]
    motor_tau: float = 0.0                # motor lag [s]; 0: none
    drag: tuple = (0.25, 0.25, 0.35)      # linear drag D [N / (m/s)] (x, y, z body-level)


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def euler_yaw_rate(x: np.ndarray) -> float:
    """psi' of the rigid-body state from its body rates (Euler-angle kinematics)."""
    return (np.sin(x[3]) * x[1] + np.cos(x[3]) * x[2]) / np.cos(x[4])


def attitude_motors(plant, x: np.ndarray, F: float, a_d: float, b_d: float,
                    yaw_acc: float) -> np.ndarray:
    """Motor thrusts of the attitude loop: collective ``F`` [N], roll/pitch set points (tilt
    clamped to ``tilt_max``), yaw angular acceleration ``yaw_acc`` [rad/s^2]; mixed, clipped."""
    af, lp = plant.airframe, plant.loop
    tilt = np.hypot(a_d, b_d)
    if tilt > lp.tilt_max:
        a_d, b_d = a_d * lp.tilt_max / tilt, b_d * lp.tilt_max / tilt
    wn, z = lp.att_wn, lp.att_zeta
    Jx, Jy, Jz = af.inertia
    M = np.array([F,
                  Jx * (wn * wn * _wrap(a_d - x[3]) - 2 * z * wn * x[0]),   # attitude PD
                  Jy * (wn * wn * _wrap(b_d - x[4]) - 2 * z * wn * x[1]),
                  Jz * yaw_acc])
    return np.clip(plant.T_inv @ M, af.u_min, af.u_max)   # u = clip(T^-1 v)


def rigid_body_rhs(plant, x: np.ndarray, cmd: np.ndarray, lag_at: int, d) -> np.ndarray:
    """The rigid body under the motor command ``cmd`` with drag against the wind ``d``; with
    motor lag the applied thrusts are the states from ``lag_at`` on (u_a' = (u - u_a) / tau_m).
    The inner loop's own states (integrators) are left for the caller to fill."""
    lag = plant.loop.motor_tau > 0
    applied = x[lag_at:lag_at + 4] if lag else cmd
    dx = np.zeros_like(x)
    dx[:12] = rb.f(x[:12], applied, plant.airframe, plant.T)
    dx[6:9] += drag_acceleration(plant, x, d)              # m v' = ... - D (v - w)
    if lag:
        dx[lag_at:lag_at + 4] = (cmd - applied) / plant.loop.motor_tau
    return dx


def drag_acceleration(plant, x: np.ndarray, wind) -> np.ndarray:
    """World-frame acceleration of the linear drag on the air-relative velocity (heading frame
    drag coefficients ``loop.drag`` [N / (m/s)]): -D (v - w) / m."""
    w = np.zeros(3) if wind is None else np.asarray(wind, float)
    g = x[5]
    cg, sg = np.cos(g), np.sin(g)
    rel = x[6:9] - w
    rel_h = np.array([cg * rel[0] + sg * rel[1], -sg * rel[0] + cg * rel[1], rel[2]])
    drag_h = -plant._drag * rel_h / plant.airframe.mass
    return np.array([cg * drag_h[0] - sg * drag_h[1], sg * drag_h[0] + cg * drag_h[1],
                     drag_h[2]])


@dataclass
class VelocityLoopPlant:
    """The rigid body, its inner velocity loop and motor limits, as a simulation plant.

    State (15, or 19 with motor lag): the 12 rigid-body states of :mod:`rigid_body`, the three
    velocity-loop integrators, then the four applied motor thrusts when ``motor_tau > 0``.
    Input: μ_ref. ``delay_s`` is the command link's transport delay per input.
    """

    airframe: rb.Airframe = M100
    loop: InnerLoop = field(default_factory=InnerLoop)
    delay_s: np.ndarray = field(default_factory=lambda: np.array([0.12, 0.12, 0.08, 0.05]))
    name: str = "rigid_body_velocity"

    def __post_init__(self):
        self.T = rb.input_matrix(self.airframe)
        self.T_inv = np.linalg.inv(self.T)
        self.delay_s = np.asarray(self.delay_s, float)
        self.input_names = INPUT_NAMES
        lag = self.loop.motor_tau > 0
        self.state_names = rb.STATE_NAMES + ("xi_l", "xi_m", "xi_n") + \
            (("u1_applied", "u2_applied", "u3_applied", "u4_applied") if lag else ())
        self.u_hover = np.zeros(4)                       # hover: zero velocity command
        self._hover_thrust = rb.trim(self.airframe)[1]
        self._kv, self._ki = np.asarray(self.loop.k_v, float), np.asarray(self.loop.k_i, float)
        self._drag = np.asarray(self.loop.drag, float)

    # -- the inner loops ---------------------------------------------------------------------
    def motor_command(self, x: np.ndarray, mu_ref: np.ndarray) -> np.ndarray:
        """The motor thrusts the inner loops command in state ``x`` for ``mu_ref`` (4,)."""
        af, lp = self.airframe, self.loop
        g = x[5]
        cg, sg = np.cos(g), np.sin(g)
        v = x[6:9]
        v_h = np.array([cg * v[0] + sg * v[1], -sg * v[0] + cg * v[1], v[2]])
        e = mu_ref[:3] - v_h
        f = self._kv * e + self._ki * x[12:15]            # a_h = K_v e + K_i xi
        f[2] += af.g                                      # f_h = a_h + g e3
        norm = np.linalg.norm(f)
        a_d = np.arcsin(np.clip(-f[1] / norm, -1.0, 1.0))  # phi_d
        b_d = np.arctan2(f[0], f[2])                      # theta_d
        return attitude_motors(self, x, af.mass * norm, a_d, b_d,
                               lp.k_r * (mu_ref[3] - euler_yaw_rate(x)))

    def f(self, x: np.ndarray, u: np.ndarray, d: np.ndarray | None = None) -> np.ndarray:
        """State derivative for the command ``u`` = μ_ref and wind ``d`` (3, world) [m/s]."""
        x = np.asarray(x, float)
        dx = rigid_body_rhs(self, x, self.motor_command(x, np.asarray(u, float)), 15, d)
        g = x[5]
        cg, sg = np.cos(g), np.sin(g)
        v_h = np.array([cg * x[6] + sg * x[7], -sg * x[6] + cg * x[7], x[8]])
        e = np.asarray(u, float)[:3] - v_h
        xi = x[12:15]
        lim = self.loop.xi_max                            # clamped integrator (anti-windup)
        dx[12:15] = np.where((np.abs(xi) >= lim) & (np.sign(e) == np.sign(xi)), 0.0, e)
        return dx

    # -- what the controller and the metrics see ---------------------------------------------
    def observe(self, x: np.ndarray) -> np.ndarray:
        """(x, y, z, ψ, u_l, u_m, u_n, ω) of the state: the velocity-level controller's view."""
        return observe_state(x)

    def pose(self, X) -> np.ndarray:
        X = np.atleast_2d(X)
        return X[:, [9, 10, 11, 5]]

    def state_from(self, eta, mu) -> np.ndarray:
        """The hover-trimmed state at pose ``eta`` with body velocity ``mu`` (level attitude)."""
        x = np.zeros(len(self.state_names))
        x[9:12], x[5] = eta[:3], eta[3]
        cg, sg = np.cos(eta[3]), np.sin(eta[3])
        x[6:9] = [cg * mu[0] - sg * mu[1], sg * mu[0] + cg * mu[1], mu[2]]
        x[2] = mu[3]
        if self.loop.motor_tau > 0:
            x[15:19] = self._hover_thrust
        return x


@dataclass
class AttitudeLoopPlant:
    """The rigid body behind an inner attitude loop: (T, φ, θ) in, as the translational model.

    T is the normalised collective thrust [m/s^2] (F = m T), φ, θ the roll and pitch set points
    of the attitude PD loop shared with :class:`VelocityLoopPlant`; the yaw is held at ``psi`` by
    a PD on the yaw angle (M_ψ = J_z (K_r (K_ψ (ψ_0 - ψ) - ψ'))). Drag and wind as there. The
    controller sees :meth:`observe`: (x, y, z, v_x, v_y, v_z), the translational state.
    """

    airframe: rb.Airframe = M100
    loop: InnerLoop = field(default_factory=InnerLoop)
    delay_s: np.ndarray = field(default_factory=lambda: np.zeros(3))
    psi: float = 0.0
    k_psi: float = 2.0                    # yaw angle P [1/s]
    T_limit: float = 2 * 9.81
    name: str = "rigid_body_thrust_attitude"

    def __post_init__(self):
        self.T = rb.input_matrix(self.airframe)
        self.T_inv = np.linalg.inv(self.T)
        self.delay_s = np.asarray(self.delay_s, float)
        self.input_names = ("T", "phi", "theta")
        lag = self.loop.motor_tau > 0
        self.state_names = rb.STATE_NAMES + \
            (("u1_applied", "u2_applied", "u3_applied", "u4_applied") if lag else ())
        self.u_hover = np.array([self.airframe.g, 0.0, 0.0])
        self.u_min = np.array([0.0, -self.loop.tilt_max, -self.loop.tilt_max])
        self.u_max = np.array([self.T_limit, self.loop.tilt_max, self.loop.tilt_max])
        self.x_min = self.x_max = None
        self._hover_thrust = rb.trim(self.airframe)[1]
        self._drag = np.asarray(self.loop.drag, float)

    def motor_command(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Motor thrusts for the set point u = (T, φ, θ)."""
        T = float(np.clip(u[0], 0.0, self.T_limit))
        yaw_acc = self.loop.k_r * (self.k_psi * _wrap(self.psi - x[5]) - euler_yaw_rate(x))
        return attitude_motors(self, x, self.airframe.mass * T, u[1], u[2], yaw_acc)

    def f(self, x: np.ndarray, u: np.ndarray, d: np.ndarray | None = None) -> np.ndarray:
        """State derivative for the set point ``u`` = (T, φ, θ) and wind ``d`` (3, world)."""
        x = np.asarray(x, float)
        return rigid_body_rhs(self, x, self.motor_command(x, np.asarray(u, float)), 12, d)

    def observe(self, x: np.ndarray) -> np.ndarray:
        """(x, y, z, v_x, v_y, v_z): the translational model's state."""
        return np.asarray(x, float)[[9, 10, 11, 6, 7, 8]]

    def pose(self, X) -> np.ndarray:
        X = np.atleast_2d(X)
        return X[:, [9, 10, 11, 5]]

    def state_from(self, position, velocity) -> np.ndarray:
        """The level state at ``position`` with world ``velocity``, yaw ``psi``."""
        x = np.zeros(len(self.state_names))
        x[9:12], x[6:9], x[5] = position, velocity, self.psi
        if self.loop.motor_tau > 0:
            x[12:16] = self._hover_thrust
        return x


def observe_state(x: np.ndarray) -> np.ndarray:
    """(x, y, z, ψ, u_l, u_m, u_n, ω) of the rigid-body state ``x`` (15,), or of each column of
    ``x`` (15, n): the position, the yaw, the world velocity turned into the heading frame, and
    the yaw rate from the body rates (Euler kinematics)."""
    a, b, g = x[3], x[4], x[5]
    cg, sg = np.cos(g), np.sin(g)
    psi_rate = (np.sin(a) * x[1] + np.cos(a) * x[2]) / np.cos(b)
    return np.array([x[9], x[10], x[11], g, cg * x[6] + sg * x[7], -sg * x[6] + cg * x[7],
                     x[8], psi_rate])
