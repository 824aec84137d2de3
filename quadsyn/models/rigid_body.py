"""The 12-state rigid-body quadcopter with four motor thrusts (the motor level of DESIGN.md).

State x = (w_a, w_b, w_g, a, b, g, v_x, v_y, v_z, x, y, z): body rates, roll a / pitch b / yaw g
(Z-Y-X Euler angles, R = Rz(g) Ry(b) Rx(a)), world-frame velocity and position. Input u: the four
motor thrusts in airframe units (k_F converts one unit into newtons)::

    (F, M_a, M_b, M_g) = v = T u                          (input transformation)
    J w' = M - w x J w                                    (Euler's rotation equation)
    (a, b, g)' = W(a, b) w                                (Euler-angle kinematics)
    m v' = R(a, b, g) e3 F - m g0 e3                      (Newton)
    p' = v

Around hover the linearization split by ``v`` gives four independent subsystems (``SUBSYSTEMS``):
x <- (w_b, b, v_x, x) by M_b, y <- (w_a, a, v_y, y) by M_a, z <- (v_z, z) by F and
yaw <- (w_g, g) by M_g. The pattern of B T^-1 is the same at every hover point (any position and
yaw); the x/y coupling of A through the yaw disappears in the heading frame (world velocity and
position rotated by Rz(-g)), which is how the motor-level controllers use it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ..checks import check_choice, check_float, check_keys, check_vector
from ..errors import RecipeError, SynthesisError

STATE_NAMES = ("w_alpha", "w_beta", "w_gamma", "alpha", "beta", "gamma",
               "v_x", "v_y", "v_z", "x", "y", "z")
INPUT_NAMES = ("u1", "u2", "u3", "u4")
VIRTUAL_INPUTS = ("F", "M_alpha", "M_beta", "M_gamma")
G0 = 9.81

# subsystem -> (state indices, index of its virtual input, index of its output in the state)
SUBSYSTEMS = {
    "x": ((1, 4, 6, 9), 2, 9),
    "y": ((0, 3, 7, 10), 1, 10),
    "z": ((8, 11), 0, 11),
    "yaw": ((2, 5), 3, 5),
}


@dataclass(frozen=True)
class Airframe:
    """Physical parameters of one quadcopter.

    Motor i sits at ``arm_length * (cos phi_i, sin phi_i)`` (phi from ``configuration``: ``plus``
    puts motor 1 on +x and goes counter-clockwise, ``x`` rotates that by -45 degrees) and spins
    with sign ``spin[i]``; its thrust is ``k_F * u_i`` [N] and its reaction moment about z is
    ``spin[i] * k_M * u_i`` [N m].
    """

    name: str
    mass: float                     # [kg]
    inertia: tuple                  # (J_xx, J_yy, J_zz) [kg m^2]
    arm_length: float               # centre to motor axis [m]
    k_F: float                      # thrust per input unit [N / unit]
    k_M: float                      # yaw moment per input unit [N m / unit]
    u_min: float                    # per-motor input bounds [unit]
    u_max: float
    configuration: str = "plus"     # plus | x
    spin: tuple = (1.0, -1.0, 1.0, -1.0)
    g: float = G0
    source: str = ""

    @property
    def J(self) -> np.ndarray:
        return np.diag(self.inertia)

    @property
    def motor_positions(self) -> np.ndarray:
        """(4, 2) motor positions in the body x-y plane [m]."""
        off = 0.0 if self.configuration == "plus" else -np.pi / 4
        phi = off + np.arange(4) * np.pi / 2
        return self.arm_length * np.column_stack([np.cos(phi), np.sin(phi)])


# The EPFL ME-425 mini-project quadcopter ("Designing an MPC for a quadcopter"): the course's
# Quad.m gives mass 8, I = diag(10, 10, 15), K = [28 x4; 0 5.6 0 -5.6; -5.6 0 5.6 0; 11 -11 11 -11]
# (so k_F = 28, arm 0.2, k_M = 11) and thrust limits [0, 1.5] per motor, in normalized units.
# Its "plus" layout and yaw-moment signs are reproduced exactly by the defaults above.
ME425 = Airframe(name="me425", mass=8.0, inertia=(10.0, 10.0, 15.0), arm_length=0.2,
                 k_F=28.0, k_M=11.0, u_min=0.0, u_max=1.5, configuration="plus",
                 source="EPFL ME-425 MPC mini-project, Quad.m (normalized units)")

# Crazyflie 2.0, from J. Foerster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter",
# BSc thesis, ETH Zurich 2015: mass 27 g, inertia diag(16.571710, 16.655602, 29.261652)e-6 kg m^2,
# thrust-to-torque ratio 0.005964552 m, thrust at full PWM
# 2.130295e-11 * 65535^2 + 1.032633e-6 * 65535 + 5.484560e-4 = 0.1597 N per motor; arm length
# 0.046 m (Bitcraze); X layout. Inputs are thrusts in newtons (k_F = 1).
CRAZYFLIE2 = Airframe(name="crazyflie2", mass=0.027,
                      inertia=(16.571710e-6, 16.655602e-6, 29.261652e-6), arm_length=0.046,
                      k_F=1.0, k_M=0.005964552, u_min=0.0, u_max=0.1597, configuration="x",
                      source="Foerster 2015, ETH Zurich BSc thesis (Crazyflie 2.0 system id.)")

# DJI Matrice 100 class: DJI's published figures (take-off mass 2.355 kg with the TB47D battery,
# 650 mm diagonal wheelbase, X layout, 3.6 kg maximum take-off weight); per-motor maximum thrust
# 17.6 N (the 3.6 kg take-off weight at a thrust-to-weight ratio of 2); inertia estimated as a
# centre body (1.4 kg, 0.2 m cube) plus four 0.24 kg motor-arm masses at 0.325 m; yaw moment
# ratio 0.016 m (13-inch propellers). Estimates, stated as such; override them in the recipe.
M100 = Airframe(name="m100", mass=2.355, inertia=(0.0290, 0.0290, 0.0600),
                   arm_length=0.325, k_F=1.0, k_M=0.016, u_min=0.0, u_max=17.6,
                   configuration="x",
                   source="DJI Matrice 100 specifications; inertia and motor figures estimated")

AIRFRAMES = {"me425": ME425, "crazyflie2": CRAZYFLIE2, "m100": M100, "default": ME425}
_AIRFRAME_KEYS = ("base", "mass", "inertia", "arm_length", "k_F", "k_M", "u_min", "u_max",
                  "configuration", "spin", "g")


def airframe_from_spec(spec, key: str) -> Airframe:
    """An airframe from a recipe value: a shipped name, or a mapping ``{base: name, <overrides>}``.

    Raises
    ------
    RecipeError
        For an unknown name, an unknown key or a malformed value.
    """
    if spec is None:
        spec = "default"
    if isinstance(spec, str):
        check_choice(spec, key, tuple(AIRFRAMES))
        return AIRFRAMES[spec]
    spec = check_keys(spec, key, _AIRFRAME_KEYS)
    base = AIRFRAMES[check_choice(spec.pop("base", "default"), f"{key}.base", tuple(AIRFRAMES))]
    kw = {}
    for k in ("mass", "arm_length", "k_F", "k_M", "g"):
        if k in spec:
            kw[k] = check_float(spec[k], f"{key}.{k}", positive=True)
    if "inertia" in spec:
        kw["inertia"] = tuple(check_vector(spec["inertia"], f"{key}.inertia", 3,
                                           positive=True).tolist())
    for k in ("u_min", "u_max"):
        if k in spec:
            kw[k] = check_float(spec[k], f"{key}.{k}")
    if "configuration" in spec:
        kw["configuration"] = check_choice(spec["configuration"], f"{key}.configuration",
                                           ("plus", "x"))
    if "spin" in spec:
        spin = check_vector(spec["spin"], f"{key}.spin", 4)
        if not set(spin.tolist()) <= {1.0, -1.0} or spin.sum() != 0:
            raise RecipeError(f"{key}.spin should hold two +1 and two -1 but is {spin.tolist()}")
        kw["spin"] = tuple(spin.tolist())
    af = replace(base, name=f"{base.name}+custom" if kw else base.name, **kw)
    if not af.u_min < af.u_max:
        raise RecipeError(f"{key}: u_min {af.u_min:g} should be below u_max {af.u_max:g}")
    return af


def input_matrix(af: Airframe) -> np.ndarray:
    """T with v = (F, M_a, M_b, M_g) = T u."""
    pos = af.motor_positions
    return np.vstack([af.k_F * np.ones(4),          # F   = k_F sum u_i
                      af.k_F * pos[:, 1],           # M_a = k_F sum y_i u_i
                      -af.k_F * pos[:, 0],          # M_b = -k_F sum x_i u_i
                      af.k_M * np.asarray(af.spin)])  # M_g = k_M sum s_i u_i


def _dynamics(x, u, af: Airframe, T, lib):
    """Shared numpy/CasADi right-hand side (``lib`` is np or ca)."""
    wa, wb, wg, a, b, g = (x[i] for i in range(6))
    v = [lib.dot(T[i], u) if lib is np else ca.mtimes(ca.DM(T[i]).T, u) for i in range(4)]
    F, Ma, Mb, Mg = v
    Jx, Jy, Jz = af.inertia
    sa, ca_, sb, cb, sg, cg = lib.sin(a), lib.cos(a), lib.sin(b), lib.cos(b), lib.sin(g), lib.cos(g)
    dwa = (Ma - (Jz - Jy) * wb * wg) / Jx       # J w' = M - w x J w
    dwb = (Mb - (Jx - Jz) * wa * wg) / Jy
    dwg = (Mg - (Jy - Jx) * wa * wb) / Jz
    da = wa + sa * sb / cb * wb + ca_ * sb / cb * wg   # (a, b, g)' = W(a, b) w
    db = ca_ * wb - sa * wg
    dg = (sa * wb + ca_ * wg) / cb
    acc = F / af.mass                           # v' = R e3 F / m - g e3
    dvx = acc * (cg * sb * ca_ + sg * sa)
    dvy = acc * (sg * sb * ca_ - cg * sa)
    dvz = acc * cb * ca_ - af.g
    return [dwa, dwb, dwg, da, db, dg, dvx, dvy, dvz, x[6], x[7], x[8]]


def f(x, u, af: Airframe = ME425, T: np.ndarray | None = None) -> np.ndarray:
    """State derivative (numpy) for state ``x`` (12,) and motor inputs ``u`` (4,)."""
    T = input_matrix(af) if T is None else T
    return np.array(_dynamics(np.asarray(x, float), np.asarray(u, float), af, T, np),
                    dtype=float)


def f_casadi(x, u, af: Airframe = ME425):
    """State derivative as a CasADi expression (``x`` 12 and ``u`` 4 symbols)."""
    return ca.vertcat(*_dynamics(x, u, af, input_matrix(af), ca))


def hover_state(position=(0.0, 0.0, 0.0), yaw: float = 0.0) -> np.ndarray:
    """The hover state at ``position`` with heading ``yaw`` (all rates and velocities zero)."""
    x = np.zeros(12)
    x[9:12] = position
    x[5] = yaw
    return x


def trim(af: Airframe, position=(0.0, 0.0, 0.0), yaw: float = 0.0, tol: float = 1e-9,
         key: str | None = None):
    """Hover trim (x_s, u_s): u_s = T^-1 (m g, 0, 0, 0), checked by f(x_s, u_s) = 0 and limits.

    ``key`` (the recipe key of the airframe) starts the error message when given.

    Raises
    ------
    SynthesisError
        When hover needs a motor input outside [u_min, u_max], or exactly at a limit (which
        leaves no headroom to control the attitude).
    """
    T = input_matrix(af)
    xs = hover_state(position, yaw)
    us = np.linalg.solve(T, [af.mass * af.g, 0.0, 0.0, 0.0])   # T u_s = (m g, 0, 0, 0)
    where = f"{key}: airframe {af.name}" if key else f"airframe {af.name}"
    res = np.max(np.abs(f(xs, us, af, T)))
    if res > tol * max(1.0, af.g):
        raise SynthesisError(f"{where}: no hover trim (residual {res:g})")
    span = af.u_max - af.u_min
    if np.any(us < af.u_min) or np.any(us > af.u_max):
        raise SynthesisError(f"{where}: hover needs u = {us[0]:.7g} per motor (mass "
                             f"{af.mass:g}, k_F {af.k_F:g}), outside "
                             f"[u_min, u_max] = [{af.u_min:.7g}, {af.u_max:.7g}]")
    if np.any(us - af.u_min <= 1e-9 * span) or np.any(af.u_max - us <= 1e-9 * span):
        raise SynthesisError(f"{where}: hover needs u = {us[0]:.7g} per motor, at the limit of "
                             f"[u_min, u_max] = [{af.u_min:.7g}, {af.u_max:.7g}]: no headroom "
                             "left to control the attitude")
    return xs, us


def linearize(af: Airframe, xs, us):
    """Exact Jacobians A = df/dx, B = df/du at (xs, us) from the CasADi form."""
    x, u = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    rhs = f_casadi(x, u, af)
    jac = ca.Function("rigid_body_jacobians", [x, u], [ca.jacobian(rhs, x), ca.jacobian(rhs, u)])
    A, B = jac(xs, us)
    return np.array(A), np.array(B)


def decompose(A: np.ndarray, B: np.ndarray, T: np.ndarray) -> dict:
    """Split (A, B) with B_bar = B T^-1 into the four subsystems of ``SUBSYSTEMS``.

    Returns ``{name: (A_i, B_i (n_i, 1), C_i (1, n_i))}``, C_i picking the subsystem's output.
    """
    Bbar = B @ np.linalg.inv(T)                 # B_bar = B T^-1
    out = {}
    for name, (idx, j, y) in SUBSYSTEMS.items():
        idx = list(idx)
        C = np.zeros((1, len(idx)))
        C[0, idx.index(y)] = 1.0
        out[name] = (A[np.ix_(idx, idx)], Bbar[idx, j:j + 1], C)
    return out


def coupling(A: np.ndarray, B: np.ndarray, T: np.ndarray) -> float:
    """Largest |entry| of A and B T^-1 outside the block pattern of the four subsystems."""
    Bbar = B @ np.linalg.inv(T)
    mask_a, mask_b = np.zeros_like(A, bool), np.zeros_like(Bbar, bool)
    for idx, j, _ in SUBSYSTEMS.values():
        mask_a[np.ix_(idx, idx)] = True
        mask_b[list(idx), j] = True
    return float(max(np.abs(A[~mask_a]).max(initial=0), np.abs(Bbar[~mask_b]).max(initial=0)))


def discretize(A, B, C, Ts: float):
    """Zero-order-hold discretization (scipy.signal.cont2discrete) with sampling time Ts."""
    from scipy.signal import cont2discrete  # imported here: scipy.signal is slow to import
    Ad, Bd, Cd, _, _ = cont2discrete((A, B, C, np.zeros((C.shape[0], B.shape[1]))), Ts, "zoh")
    return Ad, Bd, Cd


def heading_frame(x: np.ndarray) -> np.ndarray:
    """The state with velocity and position rotated into the heading frame by Rz(-yaw)."""
    x = np.array(x, float)
    c, s = np.cos(x[5]), np.sin(x[5])
    rot = np.array([[c, s], [-s, c]])
    x[6:8] = rot @ x[6:8]
    x[9:11] = rot @ x[9:11]
    return x


class RigidBodyPlant:
    """The rigid-body quadcopter as a simulation plant, with an optional constant input bias.

    Parameters
    ----------
    airframe : Airframe
    input_bias : array_like (4,), optional
        Added to every motor command inside ``f`` (a thrust bias the controller does not know).
    key : str, optional
        The recipe key of the airframe, named when it cannot hover.
    """

    name = "rigid_body"
    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, airframe: Airframe = ME425, input_bias=None, key: str | None = None):
        self.airframe = airframe
        self.T = input_matrix(airframe)
        self.bias = np.zeros(4) if input_bias is None else np.asarray(input_bias, float)
        self.delay_s = np.zeros(4)
        self.u_min = np.full(4, airframe.u_min)
        self.u_max = np.full(4, airframe.u_max)
        self.x_min = None
        self.x_max = None
        self.u_hover = trim(airframe, key=key)[1]

    def f(self, x, u):
        return f(x, np.asarray(u, float) + self.bias, self.airframe, self.T)

    def f_casadi(self, x, u):
        return f_casadi(x, u + ca.DM(self.bias), self.airframe)

    def pose(self, X) -> np.ndarray:
        X = np.atleast_2d(X)
        return X[:, [9, 10, 11, 5]]
