"""``type: terminal_region_nmpc`` and ``type: quasi_infinite_nmpc``: specs, Lemmas 1-3 and the
certificates (terminal-region NMPC slides; Chen & Allgoewer 1998 for the baseline); the
controller both build is :class:`quadsyn.controllers.terminal_set_controller.TerminalSetNMPC`
(the method, solvers, fallbacks and diagnostics are described there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..artifacts import plain as _plain
from ..certificates import certificate
from ..checks import check_float
from ..errors import RecipeError, SynthesisError
from ..models import translational as tm
from ..sets import certificate as cert
from ..sets import terminal_region as tr
from ..spec import (
    TypedSpec,
    array,
    block,
    choice,
    described,
    either,
    flag,
    identifier,
    integer,
    matrix,
    number,
    option,
    optional,
    required,
    short,
    text,
    vector,
    weight,
)
from .artifact import ArtifactSpec, kept, period_check
from .base import Family, SynthesisContext, input_constraints, register
from .terminal_set_controller import THRUST_COSTS, TerminalSetNMPC

LEVEL = "thrust_attitude"
SOLVERS = ("sqp", "rti", "ipopt")
TERMINAL_TOL = 1e-6
# casadi's stats()["success"] is False when the warm start is optimal
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
AXES = ("x", "y", "z")


@described('float', '> 0, < 90')
def _eps_c_deg(value, key):
    eps = check_float(value, key, positive=True)
    if eps >= 90:
        raise RecipeError(f"{key} should be below 90 but is {eps:g}")
    return eps


@described('float', '> g = 9.81')
def _T_limit(value, key):
    T_limit = check_float(value, key, positive=True)
    if T_limit <= tm.G:
        raise RecipeError(f"{key} = {T_limit:g} should exceed g = {tm.G:g} (hover needs T = g)")
    return T_limit


@dataclass(frozen=True, kw_only=True)
class TerminalSetSpec(TypedSpec):
    """What both thrust/attitude NMPC types share: limits, yaw, sampling, horizon, solver."""

    name: str = required(identifier(), doc="the controller's name (artifact file name)")
    delta_s: float = required(number(positive=True), doc="sampling interval of the NMPC", unit="s")
    T_limit: float = option(_T_limit, 2 * tm.G,
                            doc="normalised thrust limit (above g)", unit="m/s^2")
    eps_c_deg: float = option(_eps_c_deg, 10.0,
                              doc="tilt limit of the thrust direction (below 90)", unit="deg")
    psi: float = option(number(), 0.0, doc="the known yaw", unit="rad")
    horizon_s: float = option(number(positive=True), 1.0,
                              doc="prediction horizon (a multiple of delta_s)", unit="s")
    solver: str = option(choice(*SOLVERS), "sqp", doc="the NLP solver")
    max_iter: int = option(integer(minimum=1), 50, doc="NLP solver iteration limit")
    dual_mode: bool = option(flag(), False, doc="switch to the local law inside the terminal set")

    @property
    def steps(self) -> int:
        return int(round(self.horizon_s / self.delta_s))

    @property
    def eps_c(self) -> float:
        return math.radians(self.eps_c_deg)

    def check(self, key, ctx):
        if not self.horizon_s / self.delta_s <= 1e5:         # int() of inf or a huge grid
            raise RecipeError(f"{key}.horizon_s / delta_s = {self.horizon_s / self.delta_s:g} "
                              "should be at most 1e5 prediction steps")
        steps = self.steps
        if steps < 1 or abs(steps * self.delta_s - self.horizon_s) > 1e-9 * self.horizon_s:
            raise RecipeError(f"{key}.horizon_s = {self.horizon_s:g} should be a whole multiple "
                              f"of delta_s = {self.delta_s:g}")

    def common(self) -> dict:
        """The artifact keys both types share."""
        return {"g": tm.G, "T_limit": self.T_limit, "eps_c_deg": self.eps_c_deg,
                "psi": self.psi, "delta_s": self.delta_s, "horizon_s": self.horizon_s,
                "steps": self.steps, "solver": self.solver, "max_iter": self.max_iter,
                "dual_mode": self.dual_mode}


@dataclass(frozen=True, kw_only=True)
class TerminalRegionSpec(TerminalSetSpec):
    """``type: terminal_region_nmpc``: Lemmas 1-3 with the returning region R_delta."""

    poles: np.ndarray = required(matrix((3, 2)),
                                 doc="closed-loop poles of the local law per axis (x, y, "
                                     "z)", unit="1/s")
    U: Any = option(either("auto", vector(3)), "auto",
                    doc="input deviation bounds [Ux, Uy, Uz] (auto: Lemma 1)", unit="m/s^2")
    X: Any = option(either("auto", vector(3, positive=True)), "auto",
                    doc="position half-widths of the returning region (auto: largest)", unit="m")
    V: Any = option(either("auto", vector(3, positive=True)), "auto",
                    doc="velocity half-widths of the returning region (auto: largest)", unit="m/s")
    Q: np.ndarray = option(weight(6), np.diag(np.full(6, 10.0)),
                           doc="state weight (diagonal of 6 or 6x6 matrix)")
    r: np.ndarray = option(vector(3, nonnegative=True), np.ones(3),
                           doc="input weights r_T, r_phi, r_theta")
    # r_T on the vertical thrust T cos(phi) cos(theta) - g (default) or on T - g (the slides)
    thrust_cost: str = option(choice(*THRUST_COSTS), "vertical",
                              doc="r_T weighs the vertical thrust or T - g")

    def check(self, key, ctx):
        super().check(key, ctx)
        if isinstance(self.X, str) != isinstance(self.V, str):
            raise RecipeError(f"{key}: X and V should both be 'auto' or both be lists of 3 "
                              "numbers")


@dataclass(frozen=True, kw_only=True)
class QuasiInfiniteSpec(TerminalSetSpec):
    """``type: quasi_infinite_nmpc``: Chen & Allgoewer's ellipsoid Omega_alpha."""

    K: Any = required(either("lqr", matrix((3, 6))), doc="local linear gain (3x6), or lqr")
    Q: np.ndarray = option(weight(6), np.diag(np.full(6, 10.0)),
                           doc="state weight (diagonal of 6 or 6x6 matrix)")
    R: np.ndarray = option(weight(3, positive=True), np.eye(3),
                           doc="input weight (diagonal of 3 or 3x3 matrix)")
    kappa: float = option(number(positive=True), 1.0,
                          doc="margin kappa of the terminal cost's Lyapunov equation")
    alpha_condition: str = option(choice("exact", "lipschitz"), "exact",
                                  doc="terminal set size by the exact or the Lipschitz condition")


def _refuse_failed(checks: dict, key: str, what: str) -> None:
    for name, c in checks.items():
        if not c["passed"] and c.get("gating", True):
            raise SynthesisError(f"{key}: the {what} certificate check {name} fails with margin "
                                 f"{c['margin']:.3g}")


TRN_GUARANTEE = (
    "Lemmas 1-3 and C1*-C3* (checked on the nonlinear model): on the bounding region B the local "
    "law u_b(Kx) stays in U; from R_delta the continuous-time closed loop stays in B and is back "
    "in R_delta after delta; F = x'Px decreases at least as fast as the stage cost on R_delta. "
    "With the terminal constraint x(T_p) in R_delta and terminal cost F this gives recursive "
    "feasibility and asymptotic stability of the NMPC, provided the local law acts in continuous "
    "time. Held constant over delta (zero-order hold) the returning property does not hold "
    "(C2_returning_zoh, informative), so recursive feasibility of the sampled scheme is not "
    "certified here; whether each solve met the terminal constraint is measured per step "
    "(terminal_constraint_ok).")
QIH_GUARANTEE = (
    "Chen & Allgoewer (1998): on Omega_alpha = {x'Px <= alpha} the linear feedback u_e + Kx stays "
    "in U and x'P phi(x) <= kappa x'Px, so dF/dt <= -x'(Q + K'RK)x along the local closed loop "
    "(C1-C3, checked on the nonlinear model); with x(T_p) in Omega_alpha and terminal cost F the "
    "quasi-infinite-horizon NMPC is recursively feasible and asymptotically stable. alpha is the "
    "largest value these conditions allow (computed); C2_invariance_zoh reports whether "
    "Omega_alpha is also invariant with the feedback held over delta.")


# ---------------------------------------------------------------- terminal_region_nmpc
def synthesize_terminal_region(spec: TerminalRegionSpec, ctx: SynthesisContext) -> dict:
    """Lemmas 1-3 and the C1*-C3* certificate for ``type: terminal_region_nmpc``."""
    key, g, delta = ctx.key, tm.G, spec.delta_s
    poles = np.sort(spec.poles, axis=1)
    intervals = [tr.check_poles(poles[i], delta, f"{key}.poles", AXES[i]) for i in range(3)]
    U_auto = isinstance(spec.U, str)
    U = np.full(3, tr.lemma1_auto(g, spec.T_limit, spec.eps_c)) if U_auto else spec.U
    lemma1 = tr.check_lemma1(U, g, spec.T_limit, spec.eps_c, f"{key}.U")
    XV_auto = isinstance(spec.X, str)
    if XV_auto:
        X, V = np.array([tr.lemma2_auto(poles[i], delta, U[i]) for i in range(3)]).T
    else:
        X, V = spec.X, spec.V
    lemma2 = [tr.check_lemma2(X[i], V[i], poles[i], delta, U[i], key, AXES[i]) for i in range(3)]
    Xt = np.array([m["X_tilde"] for m in lemma2])
    Vt = np.array([m["V_tilde"] for m in lemma2])
    Q, r = spec.Q, spec.r
    K = tr.gain_matrix(poles)
    Q_star, Gamma, P = tr.lemma3(K, Q, r, U[2], g)
    checks = cert.certify_terminal_region(poles, delta, X, V, K, P, Q, r, psi=spec.psi, g=g,
                                          T_limit=spec.T_limit, eps_c=spec.eps_c, Q_star=Q_star,
                                          thrust_cost=spec.thrust_cost)
    _refuse_failed(checks, key, "terminal-region")
    eps = spec.eps_c
    vol_R = tr.box_volume(np.concatenate([X, V]))
    vol_B = tr.box_volume(np.concatenate([Xt, Vt]))
    art = {"name": spec.name, "type": "terminal_region_nmpc", "level": LEVEL, **spec.common(),
           "poles": poles, "K_p": [tr.gains(s)[0] for s in poles],
           "K_d": [tr.gains(s)[1] for s in poles],
           "U": U, "U_auto": U_auto, "lemma1_margins": lemma1,
           "ratio_interval": [list(iv) for iv in intervals], "X": X, "V": V, "X_tilde": Xt,
           "V_tilde": Vt, "XV_auto": XV_auto, "K": K, "Q": Q, "r": r,
           "thrust_cost": spec.thrust_cost, "Gamma": Gamma,
           "Q_star": Q_star, "P": P, "terminal_set_volume": vol_R, "bounding_set_volume": vol_B,
           "u_min": [0.0, -eps, -eps], "u_max": [spec.T_limit, eps, eps],
           "state_order": list(tm.STATE_NAMES), "certificate": certificate(checks, TRN_GUARANTEE)}
    return _plain(art)


# ---------------------------------------------------------------- quasi_infinite_nmpc
def synthesize_quasi_infinite(spec: QuasiInfiniteSpec, ctx: SynthesisContext) -> dict:
    """P, alpha (computed) and the ellipsoid certificate for ``type: quasi_infinite_nmpc``."""
    key, g, psi, kappa = ctx.key, tm.G, spec.psi, spec.kappa
    Q, R = spec.Q, spec.R
    K_lqr = isinstance(spec.K, str)
    K = tr.lqr_gain(Q, R, psi, g) if K_lqr else spec.K
    A, B = tm.linearisation(psi, g)
    eig = np.linalg.eigvals(A + B @ K)
    if eig.real.max() >= -kappa:
        raise SynthesisError(
            f"{key}.kappa: kappa = {kappa:g} is not below -max Re eig(A_K) = "
            f"{-eig.real.max():.4g} (Chen & Allgoewer: A_K + kappa I must be Hurwitz)")
    P = tr.qih_P(K, Q, R, kappa, psi, g)
    lo, hi = tr.input_deviation_bounds(g, spec.T_limit, spec.eps_c)
    a_u = tr.alpha_input(K, P, lo, hi)
    rem = tr.alpha_remainder(K, P, kappa, psi, g, alpha_cap=10 * a_u)
    a_rem = rem["alpha"] if spec.alpha_condition == "exact" else rem["alpha_lipschitz"]
    alpha = min(a_u, a_rem)
    checks = cert.certify_ellipsoid(K, P, alpha, kappa, Q, R, psi=psi, g=g, T_limit=spec.T_limit,
                                    eps_c=spec.eps_c, delta=spec.delta_s)
    _refuse_failed(checks, key, "quasi-infinite")
    vol = tr.ellipsoid_volume(P, alpha)
    vol_lip = tr.ellipsoid_volume(P, rem["alpha_lipschitz"])
    eps = spec.eps_c
    art = {"name": spec.name, "type": "quasi_infinite_nmpc", "level": LEVEL, **spec.common(),
           "K": K, "K_lqr": K_lqr, "Q": Q, "R": R, "kappa": kappa, "P": P,
           "alpha": alpha, "alpha_condition": spec.alpha_condition, "alpha_input": a_u,
           "alpha_remainder": rem["alpha"],
           "alpha_remainder_capped": rem["alpha"] >= 10 * a_u * (1 - 1e-12),
           "alpha_lipschitz": rem["alpha_lipschitz"], "alpha_method": rem["method"],
           "terminal_set_volume": vol, "terminal_set_volume_lipschitz": vol_lip,
           "u_min": [0.0, -eps, -eps], "u_max": [spec.T_limit, eps, eps],
           "state_order": list(tm.STATE_NAMES), "certificate": certificate(checks, QIH_GUARANTEE)}
    ratios = {}
    for other in ctx.artifacts.values():
        if isinstance(other, dict) and other.get("type") == "terminal_region_nmpc":
            ratios[other["name"]] = {
                "R_delta_over_Omega": other["terminal_set_volume"] / vol,
                "B_over_Omega": other["bounding_set_volume"] / vol,
                "R_delta_over_Omega_lipschitz": other["terminal_set_volume"] / vol_lip}
    if ratios:
        art["volume_ratios"] = ratios
    return _plain(art)


def build(artifact: dict) -> TerminalSetNMPC:
    """The ready controller from its artifact (solver built now)."""
    return TerminalSetNMPC(artifact)


def figures(artifacts: dict, traces: dict) -> list:
    """Both families' report figures, drawn together (:mod:`.terminal_region_figures`,
    imported here so that importing the controllers does not import matplotlib)."""
    from .terminal_region_figures import figures as draw
    return draw(artifacts, traces)


@dataclass(frozen=True, kw_only=True)
class TerminalSetArtifact(ArtifactSpec):
    """What both thrust/attitude NMPC artifacts hold: the OCP's settings and limits."""

    g: float = required(number(positive=True), doc="gravity [m/s^2]")
    T_limit: float = required(number(positive=True), doc="thrust limit [m/s^2]")
    eps_c_deg: float = required(number(positive=True, maximum=90.0), doc="tilt limit [deg]")
    psi: float = required(number(), doc="yaw [rad]")
    delta_s: float = required(period_check, doc="sampling (control) period [s]")
    horizon_s: float = required(number(positive=True), doc="horizon [s]")
    steps: int = required(integer(minimum=1), doc="shooting intervals")
    solver: str = required(choice(*SOLVERS), doc="the NLP solver")
    max_iter: int = required(integer(minimum=1), doc="iteration cap")
    dual_mode: bool = required(flag(), doc="apply the local law inside the terminal set")
    K: list = required(array((3, 6)), doc="the local (terminal) law's gain")
    Q: list = required(array((6, 6)), doc="state weight")
    P: list = required(array((6, 6)), doc="terminal weight")
    u_min: list = required(array((3,)), doc="input lower bound")
    u_max: list = required(array((3,)), doc="input upper bound")
    state_order: list = required(kept(lambda v, k: _names(v, k, 6)), doc="the state names")
    terminal_set_volume: float = required(number(nonnegative=True), doc="its volume")


def _names(v, k, n):
    if not isinstance(v, list) or len(v) != n or not all(isinstance(x, str) for x in v):
        raise RecipeError(f"{k} should be a list of {n} state names but is {short(v)}")
    return v


@dataclass(frozen=True, kw_only=True)
class TerminalRegionArtifact(TerminalSetArtifact):
    """``terminal_region_nmpc``'s YAML: Lemmas 1-3, the region R_delta and its certificate."""

    poles: list = required(array((3, 2)), doc="closed-loop poles per axis")
    K_p: list = required(array((3,)), doc="position gains")
    K_d: list = required(array((3,)), doc="velocity gains")
    U: list = required(array((3,)), doc="the input box of Lemma 1")
    U_auto: bool = required(flag(), doc="U was computed")
    lemma1_margins: dict = required(block(), doc="Lemma 1's margins")
    ratio_interval: list = required(array((3, 2)), doc="Lemma 2's ratio intervals")
    X: list = required(array((3,)), doc="position box")
    V: list = required(array((3,)), doc="velocity box")
    X_tilde: list = required(array((3,)), doc="tightened position box")
    V_tilde: list = required(array((3,)), doc="tightened velocity box")
    XV_auto: bool = required(flag(), doc="X, V were computed")
    r: list = required(array((3,)), doc="input weights")
    thrust_cost: str = required(choice(*THRUST_COSTS), doc="what r_T weighs")
    Gamma: list = required(array((6, 6)), doc="Lemma 3's Gamma")
    Q_star: list = required(array((6, 6)), doc="Lemma 3's Q*")
    bounding_set_volume: float = required(number(nonnegative=True), doc="volume of B")


@dataclass(frozen=True, kw_only=True)
class QuasiInfiniteArtifact(TerminalSetArtifact):
    """``quasi_infinite_nmpc``'s YAML: Chen & Allgoewer's P, alpha and the ellipsoid."""

    K_lqr: bool = required(flag(), doc="K is the LQR gain")
    R: list = required(array((3, 3)), doc="input weight")
    kappa: float = required(number(positive=True), doc="the decay margin kappa")
    alpha: float = required(number(nonnegative=True), doc="the ellipsoid's level")
    alpha_condition: str = required(choice("exact", "lipschitz"), doc="how alpha was bounded")
    alpha_input: float = required(number(nonnegative=True), doc="alpha from the inputs")
    alpha_remainder: float = required(number(nonnegative=True), doc="alpha from the remainder")
    alpha_remainder_capped: bool = required(flag(), doc="the remainder's alpha hit its cap")
    alpha_lipschitz: float = required(number(nonnegative=True), doc="alpha, Lipschitz bound")
    alpha_method: str = required(text(), doc="how the remainder was bounded")
    terminal_set_volume_lipschitz: float = required(number(nonnegative=True),
                                                    doc="its volume, Lipschitz alpha")
    volume_ratios: dict | None = option(optional(block()), None,
                                        doc="volumes against the terminal_region artifacts")


def period(artifact: dict) -> float:
    """The sampling period ``delta_s``."""
    return float(artifact["delta_s"])


# the stated constraints are the input bounds u_min = (0, -eps_c, -eps_c), u_max = (T_limit,
# eps_c, eps_c): the tilt limit eps_c bounds the commanded attitude, an input of this level
TERMINAL_REGION = register(Family("terminal_region_nmpc", LEVEL, TerminalRegionSpec,
                                  synthesize_terminal_region, build,
                                  artifact=TerminalRegionArtifact, period=period,
                                  constraints=input_constraints, figures=figures))
QUASI_INFINITE = register(Family("quasi_infinite_nmpc", LEVEL, QuasiInfiniteSpec,
                                 synthesize_quasi_infinite, build,
                                 artifact=QuasiInfiniteArtifact, period=period,
                                 constraints=input_constraints, figures=figures))
