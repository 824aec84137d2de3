"""The velocity-input model of the NMPC-vs-baseline paper (Drones 2023, eq. 20) with input delay.

Dynamics, for the point of interest at (dx, dy) from the centre of mass::

    mu_ref(t - tau) = M(pi, omega) mu_dot + C(pi, omega) mu          (eq. 20)
    eta_dot = J(psi) mu                                              (kinematics)

with eta = (x, y, z, psi), mu = (u_l, u_m, u_n, omega) and tau a per-axis input delay. The state
of :class:`VelocityModel` is x = (eta, mu) in R^8, the input mu_ref in R^4.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..checks import short, too_big, too_big_error
from ..errors import ModelError

PARAM_NAMES = tuple(f"p{i}" for i in range(1, 19))
AXES = ("u_l", "u_m", "u_n", "omega")
MODEL_DELAY_MAX_S = 10.0   # an input delay of a velocity loop [s]; the predictor's history grows
# |p| of every parameter read from a file: M's diagonal is a velocity loop's time constant over
# its gain [s], C's its inverse gain; 1e4 is a 10,000 s time constant at unit gain, far beyond
# any vehicle, and keeps M^-1 C and every product in the predictor and the solvers finite
PARAM_BOUND = 1e4
STATE_NAMES = ("x", "y", "z", "psi", "u_l", "u_m", "u_n", "omega")
INPUT_NAMES = ("u_l_ref", "u_m_ref", "u_n_ref", "omega_ref")
# per axis: (inertia-like parameter on the diagonal of M, damping-like one on that of C)
DIAGONAL_PAIRS = (("p1", "p9"), ("p3", "p11"), ("p5", "p13"), ("p8", "p18"))
DIAGONAL = tuple(n for pair in zip(*DIAGONAL_PAIRS) for n in pair)   # p1 p3 p5 p8 p9 p11 p13 p18
# the parameter layout: index into params (p1 = params[0]); used only in this module
# their indices in the 18 parameters (the one place of these lists: use them, never a copy)
M_INDEX = np.array([PARAM_NAMES.index(m) for m, _ in DIAGONAL_PAIRS])    # 0, 2, 4, 7
C_INDEX = np.array([PARAM_NAMES.index(c) for _, c in DIAGONAL_PAIRS])    # 8, 10, 12, 17
DIAGONAL_INDEX = np.concatenate([M_INDEX, C_INDEX])


def param_index(name: str) -> int:
    """Position of parameter ``name`` ('p1' ... 'p18') in ``params``."""
    return PARAM_NAMES.index(name)


def diagonal_params(m_diagonal, c_diagonal) -> np.ndarray:
    """The 18 parameters of a decoupled model with diagonals M = diag(m), C = diag(c)."""
    p = np.zeros(len(PARAM_NAMES))
    p[M_INDEX] = m_diagonal
    p[C_INDEX] = c_diagonal
    return p
# structure second_order: mu_dot joins the state, one coefficient J2 per axis (eq. S1)
SECOND_ORDER_STATES = ("u_l_dot", "u_m_dot", "u_n_dot", "omega_dot")


def inertia_matrix(p, omega, dx: float, dy: float, lib=np):
    """M(pi, omega) of eq. 20 (``p`` indexed p[0] = p1)."""
    z = 0 * omega
    return _mat(lib, [[p[0] + z, z, z, dx * omega * p[1]],
                      [z, p[2] + z, z, dy * omega * p[3]],
                      [z, z, p[4] + z, z],
                      [dx * omega * p[5], dy * omega * p[6], z, p[7] + z]])


def damping_matrix(p, omega, dx: float, dy: float, lib=np):
    """C(pi, omega) of eq. 20."""
    z = 0 * omega
    w2 = omega * omega
    return _mat(lib, [[p[8] + z, z, z, dx * omega * p[9]],
                      [z, p[10] + z, z, dy * omega * p[11]],
                      [z, z, p[12] + z, z],
                      [dy * w2 * p[13], dx * w2 * p[14], z,
                       dx * dx * w2 * p[15] + dy * dy * w2 * p[16] + p[17]]])


def jacobian(psi, dx: float, dy: float, lib=np):
    """J(psi): body velocities of the point of interest to world-frame rates, eta_dot = J mu."""
    c, s = lib.cos(psi), lib.sin(psi)
    z = 0 * psi
    return _mat(lib, [[c, -s, z, -(dx * s + dy * c)],
                      [s, c, z, dx * c - dy * s],
                      [z, z, z + 1, z],
                      [z, z, z, z + 1]])


def jacobian_inverse(psi, dx: float, dy: float) -> np.ndarray:
    """J(psi)^-1 in closed form (J is block triangular with a rotation block)."""
    c, s = np.cos(psi), np.sin(psi)
    # [u_l; u_m] = Rz' ([xdot; ydot] - omega * r),  r = (-(dx s + dy c), dx c - dy s)
    return np.array([[c, s, 0.0, dy],
                     [-s, c, 0.0, -dx],
                     [0.0, 0.0, 1.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


def _mat(lib, rows):
    if lib is np:
        return np.array(rows, dtype=float)
    return ca.vertcat(*[ca.horzcat(*r) for r in rows])


def mu_dot(p, mu, mu_ref, dx: float, dy: float) -> np.ndarray:
    """mu_dot = M^-1 (mu_ref - C mu), eq. 20 solved for the acceleration."""
    M = inertia_matrix(p, mu[3], dx, dy)
    C = damping_matrix(p, mu[3], dx, dy)
    return np.linalg.solve(M, mu_ref - C @ mu)


@dataclass(frozen=True)
class VelocityModel:
    """The identified velocity-input model, ready to simulate.

    Parameters
    ----------
    params : array_like, shape (18,)
        p1 ... p18 of eq. 20.
    delay_s : array_like, shape (4,)
        Input delay per axis (u_l, u_m, u_n, omega) [s].
    dx, dy : float
        Point-of-interest offset from the centre of mass [m].
    """

    params: np.ndarray
    delay_s: np.ndarray = field(default_factory=lambda: np.zeros(4))
    dx: float = 0.0
    dy: float = 0.0
    structure: str = "diagonal"
    name: str = "model"
    state_names: tuple = STATE_NAMES
    input_names: tuple = INPUT_NAMES
    u_min: np.ndarray | None = None
    u_max: np.ndarray | None = None
    x_min: np.ndarray | None = None
    x_max: np.ndarray | None = None
    j2: np.ndarray | None = None     # second_order: J2 mu_ddot + M mu_dot + C mu = mu_ref (eq. S1)

    def __post_init__(self):
        p = np.asarray(self.params, dtype=float)
        if p.shape != (18,):
            raise ModelError(f"params has shape {p.shape} but should be (18,)")
        object.__setattr__(self, "params", p)
        d = np.asarray(self.delay_s, dtype=float)
        if d.shape != (4,) or np.any(d < 0):
            raise ModelError(f"{self.name}: delay_s should be 4 non-negative values but is "
                             f"{d.tolist()}")
        object.__setattr__(self, "delay_s", d)
        object.__setattr__(self, "_diagonal_only", self.dx == 0 and self.dy == 0)
        if self.j2 is not None:
            j2 = np.asarray(self.j2, dtype=float)
            if j2.shape != (4,) or not np.all(j2 > 0):
                raise ModelError(f"J2 should be 4 positive values but is {j2.tolist()}")
            object.__setattr__(self, "j2", j2)
            if self.state_names == STATE_NAMES:
                object.__setattr__(self, "state_names", STATE_NAMES + SECOND_ORDER_STATES)

    @property
    def is_second_order(self) -> bool:
        return self.j2 is not None

    def first_order(self) -> VelocityModel:
        """The paper's first-order form of a second_order model (itself for the others).

        J2 s^2 + m s + c = (m s + c)(1 + (J2/m) s) - (c J2/m) s, and 1/(1 + T s) ~ e^{-T s}:
        the reduction keeps M and C and lengthens each delay by T = J2/m.
        """
        if self.j2 is None:
            return self
        extra = self.j2 / self.M_diagonal
        return VelocityModel(self.params, self.delay_s + extra, self.dx, self.dy,
                             structure="diagonal", name=self.name, u_min=self.u_min,
                             u_max=self.u_max)

    # -- dynamics -------------------------------------------------------------------------
    def f(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """x_dot = (J(psi) mu, M^-1 (mu_ref - C mu)) for x = (eta, mu), u = mu_ref (delayed)."""
        p, mu = self.params, x[4:8]
        if self.j2 is not None:
            mdot = x[8:12]
            # J2 mu_ddot = mu_ref - M mu_dot - C mu   (eq. S1)
            acc2 = (u - self.M(mu[3]) @ mdot - self.C(mu[3]) @ mu) / self.j2
            return np.concatenate([jacobian(x[3], self.dx, self.dy) @ mu, mdot, acc2])
        if self._diagonal_only:
            # offsets zero: M and C are diagonal, eq. 20 decouples per axis
            acc = (u - p[C_INDEX] * mu) / p[M_INDEX]
            c, s = np.cos(x[3]), np.sin(x[3])
            return np.array([c * mu[0] - s * mu[1], s * mu[0] + c * mu[1], mu[2], mu[3],
                             acc[0], acc[1], acc[2], acc[3]])
        eta_dot = jacobian(x[3], self.dx, self.dy) @ mu
        return np.concatenate([eta_dot, mu_dot(p, mu, u, self.dx, self.dy)])

    def f_casadi(self, x, u):
        """The same equations on CasADi symbols (SX or MX)."""
        p = [float(v) for v in self.params]
        mu = x[4:8]
        M = inertia_matrix(p, mu[3], self.dx, self.dy, lib=ca)
        C = damping_matrix(p, mu[3], self.dx, self.dy, lib=ca)
        J = jacobian(x[3], self.dx, self.dy, lib=ca)
        if self.j2 is not None:
            mdot = x[8:12]
            return ca.vertcat(J @ mu, mdot, (u - M @ mdot - C @ mu) / ca.DM(self.j2))
        return ca.vertcat(J @ mu, ca.solve(M, u - C @ mu))

    def observe(self, x: np.ndarray) -> np.ndarray:
        """(eta, mu): what a velocity-level controller sees (a second-order model's
        accelerations are internal)."""
        return np.asarray(x)[:8]

    def mu_f(self, mu: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The velocity dynamics alone, mu_dot(mu, mu_ref)."""
        return mu_dot(self.params, mu, u, self.dx, self.dy)

    @property
    def M_diagonal(self) -> np.ndarray:
        """(p1, p3, p5, p8): the diagonal of M, the whole of it with offsets zero (eq. 20)."""
        return self.params[M_INDEX]

    @property
    def C_diagonal(self) -> np.ndarray:
        """(p9, p11, p13, p18): the diagonal of C, the whole of it with offsets zero (eq. 20)."""
        return self.params[C_INDEX]

    def M(self, omega: float) -> np.ndarray:
        return inertia_matrix(self.params, omega, self.dx, self.dy)

    def C(self, omega: float) -> np.ndarray:
        return damping_matrix(self.params, omega, self.dx, self.dy)

    # -- plant protocol -------------------------------------------------------------------
    @staticmethod
    def pose(X: np.ndarray) -> np.ndarray:
        return np.asarray(X)[..., :4]

    # -- serialization --------------------------------------------------------------------
    def to_dict(self) -> dict:
        out = {"kind": "velocity", "structure": self.structure,
               "params": {k: float(v) for k, v in zip(PARAM_NAMES, self.params)},
               "delay_s": {k: float(v) for k, v in zip(AXES, self.delay_s)},
               "point_of_interest": {"dx": float(self.dx), "dy": float(self.dy)}}
        if self.j2 is not None:
            red = self.first_order()
            out["J2"] = {k: float(v) for k, v in zip(AXES, self.j2)}
            out["first_order_reduction"] = {
                "method": "J2 s^2 + m s + c ~ (m s + c) e^{-(J2/m) s}: params kept, each delay "
                          "lengthened by J2/m",
                "delay_s": {k: float(v) for k, v in zip(AXES, red.delay_s)}}
        return out

    @classmethod
    def from_dict(cls, data: dict, source: str = "model") -> VelocityModel:
        """Build from a ``model.yaml`` mapping; errors name ``source`` and the key."""
        if not isinstance(data, dict):
            raise ModelError(f"{source}: should be a mapping with kind, params, delay_s")
        if data.get("kind") != "velocity":
            raise ModelError(f"{source}: kind should be 'velocity' but is {data.get('kind')!r}")
        params = data.get("params")
        if not isinstance(params, dict) or any(k not in params for k in PARAM_NAMES):
            missing = [k for k in PARAM_NAMES if not isinstance(params, dict) or k not in params]
            raise ModelError(f"{source}: params is missing {', '.join(missing[:3])}"
                             f"{' ...' if len(missing) > 3 else ''} (all of p1..p18 are required)")
        p = np.array([_number(params[k], f"{source}: params.{k}") for k in PARAM_NAMES])
        delay = data.get("delay_s")
        if delay is None:                      # a model without input delays
            delay = {a: 0.0 for a in AXES}
        if not isinstance(delay, dict) or any(a not in delay for a in AXES):
            raise ModelError(f"{source}: delay_s should map each of {', '.join(AXES)} to a delay "
                             f"in seconds but is {short(delay)}")
        d = np.array([_number(delay[a], f"{source}: delay_s.{a}", 0.0, MODEL_DELAY_MAX_S,
                              "s; an input delay of a velocity loop") for a in AXES])
        poi = data.get("point_of_interest") or {}
        if not isinstance(poi, dict):
            raise ModelError(f"{source}: point_of_interest should map dx, dy to metres but is "
                             f"{short(poi)}")
        dx, dy = (_number(poi.get(k, 0.0), f"{source}: point_of_interest.{k}", -10.0, 10.0,
                          "m from the centre of mass") for k in ("dx", "dy"))
        j2 = None
        if data.get("J2") is not None:
            j2d = data["J2"]
            if not isinstance(j2d, dict) or any(a not in j2d for a in AXES):
                raise ModelError(f"{source}: J2 should map {', '.join(AXES)} to positive numbers")
            try:
                j2 = np.array([float(j2d[a]) for a in AXES])
            except (TypeError, ValueError, OverflowError):
                raise ModelError(f"{source}: J2 holds a non-numeric value") from None
            if not np.all(j2 > 0):
                raise ModelError(f"{source}: J2 should be positive but is {j2.tolist()}")
        elif data.get("structure") == "second_order":
            raise ModelError(f"{source}: structure is second_order but J2 is missing")
        model = cls(p, d, dx, dy, structure=str(data.get("structure", "diagonal")), j2=j2)
        model.check_physical(source)
        return model

    def check_physical(self, source: str) -> None:
        """Refuse parameters no vehicle has, naming ``source`` and the parameter: the inertia
        terms of M's diagonal (p1, p3, p5, p8) must be positive, the drag terms of C's diagonal
        (p9, p11, p13, p18) non-negative, and every |p| at most :data:`PARAM_BOUND`. Every model
        read from a file (model.yaml, a plant's model, a controller's embedded model) passes
        here; synthesize asks more (:meth:`check_invertible`: C positive, M invertible)."""
        for i, name in enumerate(PARAM_NAMES):
            v = self.params[i]
            if abs(v) > PARAM_BOUND:
                raise ModelError(f"{source}: params.{name} should be at most {PARAM_BOUND:g} in "
                                 f"magnitude (a velocity loop's time constant over its gain "
                                 f"[s] or its inverse gain) but is {v:g}")
        for name, v in zip((m for m, _ in DIAGONAL_PAIRS), self.M_diagonal):
            if v == 0:
                raise ModelError(f"{source}: the inertia matrix M of eq. 20 is singular: "
                                 f"params.{name} is 0 (p1, p3, p5, p8 should be positive)")
            if not v > 0:
                raise ModelError(f"{source}: params.{name} should be positive (an inertia term "
                                 f"on the diagonal of M, eq. 20) but is {v:g}")
        for name, v in zip((c for _, c in DIAGONAL_PAIRS), self.C_diagonal):
            if not v >= 0:
                raise ModelError(f"{source}: params.{name} should be non-negative (a drag term "
                                 f"on the diagonal of C, eq. 20) but is {v:g}")

    def check_invertible(self, source: str, omega_max: float = 3.0) -> None:
        """Refuse a model whose M is singular (or nearly) for |omega| <= omega_max."""
        for w in np.linspace(-omega_max, omega_max, 13):
            cond = np.linalg.cond(self.M(w))
            if not np.isfinite(cond) or cond > 1e8:
                raise ModelError(f"{source}: the inertia matrix M of eq. 20 is singular at "
                                 f"omega = {w:.2f} rad/s (condition number {cond:.3g}); "
                                 "p1, p3, p5, p8 must be non-zero")
        pd = self.params[DIAGONAL_INDEX]
        if np.any(pd <= 0):
            raise ModelError(f"{source}: the diagonal parameters {', '.join(DIAGONAL)} "
                             "should be positive for a stable model but are "
                             f"{pd.round(4).tolist()}")


def _number(value, key: str, lo: float | None = None, hi: float | None = None,
            why: str = "") -> float:
    """``value`` as a finite float within [lo, hi], or a ModelError naming the file and key."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ModelError(f"{key} should be a number but is {short(value)}")
    if too_big(value):                     # an integer of hundreds of digits
        raise too_big_error(key, value, ModelError)
    v = float(value)
    if not np.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
        span = "finite" if lo is None else f"between {lo:g} and {hi:g} ({why})"
        raise ModelError(f"{key} should be {span} but is {v:g}")
    return v
