"""Synthesis shared by the motor-level linear controllers: trim, split, LQR, terminal sets.

For each of the four subsystems (x, y, z, yaw) of :mod:`quadsyn.models.rigid_body` this module
discretizes the hover linearization (ZOH, Ts), derives box bounds on the subsystem's virtual
input from the motor limits around the hover trim, solves the discrete LQR (Riccati P, gain K),
computes the maximal positively invariant set of x+ = (A + B K) x inside the state and input
constraints, and certifies it (LPs, seeded sampling, admissibility, motor limits).

Input bounds. Each virtual input j gets a share s_j of every motor's headroom; with
u = u_s + T^-1 dv, motor i moves by sum_j c_ij dv_j (c = T^-1), so bounds with
|c_ij| dv_j <= s_j * headroom_i in the direction dv_j pushes motor i keep every motor in
[u_min, u_max] as long as the shares of the inputs touching a motor sum to at most 1.

Weights. ``R`` weights the subsystem input normalized by its bound (dv / max|bound|), so one
recipe suits airframes whose moments differ by orders of magnitude.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import solve_discrete_are

from ..artifacts import plain  # noqa: F401  (re-exported for the motor family)
from ..certificates import certificate, check
from ..checks import check_float, check_keys, check_vector, check_weight
from ..errors import RecipeError, SynthesisError
from ..models import rigid_body as rb
from ..sets.invariant import (
    NotConvergedError,
    invariance_by_sampling,
    invariance_margin_lp,
    max_invariant_set,
)
from ..sets.polytope import Polytope
from ..spec import (
    TypedSpec,
    array,
    block,
    choice,
    described,
    flag,
    identifier,
    integer,
    keyed,
    number,
    option,
    required,
    text,
)
from .artifact import ArtifactSpec, period_check
from .base import Constraints
from .period import PERIOD_RANGE_S

SET_TOL = 1e-9      # the LP, sampling and subset tests of quadsyn.sets decide to 1e-9
MOTOR_TOL = 1e-12   # a motor exactly at its limit over the input box is allowed

SUBS = ("x", "y", "z", "yaw")
DEFAULT_Q = {"x": [1.0, 20.0, 2.0, 5.0], "y": [1.0, 20.0, 2.0, 5.0], "z": [2.0, 10.0],
             "yaw": [1.0, 10.0]}
DEFAULT_R = {"x": 1.0, "y": 1.0, "z": 1.0, "yaw": 1.0}
SOLVERS = ("daqp", "qrqp", "osqp", "hpipm", "proxqp", "qpoases")


def default_shares(af: rb.Airframe) -> dict:
    w = 0.3 if af.configuration == "plus" else 0.15
    return {"F": 0.5, "M_alpha": w, "M_beta": w, "M_gamma": 0.2}


@described('string or mapping', 'a shipped airframe or {base, <overrides>}')
def _airframe(value, key):
    """The recipe value as given (it is recorded in the artifact), once it parses."""
    rb.airframe_from_spec(value, key)
    return value


def _sub_weights(defaults: dict, is_q: bool):
    """``{x: .., y: .., z: .., yaw: ..}`` weights per subsystem; missing ones take defaults."""
    sizes = {s: len(rb.SUBSYSTEMS[s][0]) if is_q else 1 for s in SUBS}

    def check(value, key):
        given = check_keys(value, key, SUBS)
        return {s: check_weight(given.get(s, defaults[s]), f"{key}.{s}", sizes[s],
                                positive=not is_q) for s in SUBS}
    each = "weight" if is_q else "positive weight"
    return described("mapping", f"keys among {', '.join(SUBS)}; each a {each}, a diagonal or "
                                "a matrix")(check)


@described('mapping', 'keys among x, y, z, yaw; each [lower < 0 < upper]')
def _output_limits(value, key):
    out = {}
    for s, v in check_keys(value, key, SUBS).items():
        lim = check_vector(v, f"{key}.{s}", 2)
        if not lim[0] < lim[1]:
            raise RecipeError(f"{key}.{s} should be [lower, upper] with lower < upper but is "
                              f"{lim.tolist()}")
        if not lim[0] < 0 < lim[1]:
            o = rb.STATE_NAMES[rb.SUBSYSTEMS[s][2]]
            raise RecipeError(
                f"{key}.{s} = [{lim[0]:g}, {lim[1]:g}] leaves no invariant terminal "
                f"set: the terminal set is the maximal invariant set of the LQR loop around hover "
                f"at {o} = 0, which these limits exclude (they need lower < 0 < upper)")
        out[s] = lim
    return out


@described('float', '> 0, < 90')
def _angle_limit(value, key):
    angle = check_float(value, key, positive=True)
    if angle >= 90:
        raise RecipeError(f"{key} should be below 90 but is {angle:g}")
    return angle


@dataclass(frozen=True, kw_only=True)
class MotorSpec(TypedSpec):
    """What every motor-level family shares: the airframe (a shipped name or a mapping
    ``{base, <overrides>}``), the sampling time and the horizon. The airframe must hover."""

    name: str = required(identifier(), doc="the controller's name (artifact file name)")
    airframe: Any = option(_airframe, "default",
                           doc="a shipped airframe name or {base, <overrides>}")
    Ts: float = option(number(positive=True, minimum=PERIOD_RANGE_S[0],
                              maximum=PERIOD_RANGE_S[1],
                              why="s; a control loop runs at 0.1 Hz to 1 kHz"), 0.2,
                       doc="sampling time of the controller", unit="s")
    N: int = option(integer(minimum=1, maximum=500, why="prediction steps"), 20,
                    doc="prediction horizon in steps")

    @property
    def af(self) -> rb.Airframe:
        return rb.airframe_from_spec(self.airframe, "airframe")

    def check(self, key, ctx):
        rb.trim(self.af, key=f"{key}.airframe")        # refuse an airframe that cannot hover


@dataclass(frozen=True, kw_only=True)
class LinearMotorSpec(MotorSpec):
    """The keys of the linear motor-level MPCs (``linear_mpc``, ``offset_free_mpc``)."""

    Q: dict = option(_sub_weights(DEFAULT_Q, True), _sub_weights(DEFAULT_Q, True)({}, "Q"),
                     doc="state weight per subsystem {x, y, z, yaw} (diagonal or matrix)")
    R: dict = option(_sub_weights(DEFAULT_R, False), _sub_weights(DEFAULT_R, False)({}, "R"),
                     doc="input weight per subsystem {x, y, z, yaw}")
    angle_limit_deg: float = option(_angle_limit, 2.0,
                                    doc="bound on roll and pitch (below 90)", unit="deg")
    angle_tightening_deg: float = option(number(nonnegative=True), 0.2,
                                         doc="margin the MPC keeps inside "
                                             "angle_limit_deg", unit="deg")
    input_share: dict = option(keyed(rb.VIRTUAL_INPUTS, number(positive=True)), {},
                               doc="share of the motor range per virtual input (F, M_alpha, "
                                   "M_beta, M_gamma)")
    output_limits: dict = option(_output_limits, {},
                                 doc="[lower, upper] on each subsystem's output {x, y, z, "
                                     "yaw}", unit="m, rad")
    heading_frame: bool = option(flag(), True, doc="track in the heading (yaw-rotated) frame")
    solver: str = option(choice(*SOLVERS), "daqp", doc="the QP solver")
    max_iterations: int = option(integer(minimum=1), 100, doc="QP solver iteration limit")
    samples: int = option(integer(minimum=0), 2000,
                          doc="random states sampled to check the terminal set")
    seed: int = option(integer(), 0, doc="seed of the terminal-set samples")

    def check(self, key, ctx):
        super().check(key, ctx)
        if self.angle_tightening_deg >= self.angle_limit_deg:
            raise RecipeError(f"{key}.angle_tightening_deg ({self.angle_tightening_deg:g}) "
                              f"should be below angle_limit_deg ({self.angle_limit_deg:g})")
        shares = {**default_shares(self.af), **self.input_share}
        input_bounds(self.af, shares, key)              # the shares fit every motor's headroom
        return self.replace(input_share=shares)


def input_bounds(af: rb.Airframe, shares: dict, key: str) -> tuple[np.ndarray, np.ndarray]:
    """Box bounds (lower, upper) on dv = v - v_s that keep every motor inside its limits."""
    T = rb.input_matrix(af)
    c = np.linalg.inv(T)                                 # u - u_s = T^-1 dv
    _, us = rb.trim(af)
    up, down = af.u_max - us, us - af.u_min              # per-motor headroom
    s = np.array([shares[k] for k in rb.VIRTUAL_INPUTS])
    touch = np.abs(c) > 1e-12 * np.abs(c).max()
    load = (touch * s).sum(axis=1)
    if np.any(load > 1 + 1e-12):
        i = int(np.argmax(load))
        raise RecipeError(f"{key}.input_share: the inputs acting on motor {i + 1} take "
                          f"{load[i]:g} of its headroom (at most 1)")
    lo, hi = np.empty(4), np.empty(4)
    for j in range(4):
        ci = c[:, j]
        m = touch[:, j]
        # dv_j > 0 moves motor i by c_ij dv_j: up by c_ij > 0, down by c_ij < 0
        hi[j] = np.min(np.where(ci[m] > 0, s[j] * up[m] / np.abs(ci[m]),
                                s[j] * down[m] / np.abs(ci[m])))
        lo[j] = -np.min(np.where(ci[m] > 0, s[j] * down[m] / np.abs(ci[m]),
                                 s[j] * up[m] / np.abs(ci[m])))
    return lo, hi


def motor_margin(af: rb.Airframe, lo: np.ndarray, hi: np.ndarray) -> float:
    """Smallest distance of any motor from its limits over the 16 corners of the dv box."""
    T = rb.input_matrix(af)
    _, us = rb.trim(af)
    corners = np.array(np.meshgrid(*zip(lo, hi))).reshape(4, -1).T
    u = us + corners @ np.linalg.inv(T).T
    return float(min((af.u_max - u).min(), (u - af.u_min).min()))


def dlqr(A, B, Q, R):
    """Discrete LQR: P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q, K = -(R + B'PB)^-1 B'PA."""
    P = solve_discrete_are(A, B, Q, R)
    K = -np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    return K, P


def constraint_polytope(sub: str, K, lo, hi, angle, limit) -> tuple[Polytope, Polytope]:
    """(state constraints, state+input constraints through u = K x) for subsystem ``sub``."""
    idx, _, out = rb.SUBSYSTEMS[sub]
    n = len(idx)
    rows, rhs = [], []
    if sub in ("x", "y"):                                # |pitch| or |roll| <= angle
        e = np.eye(n)[1]
        rows += [e, -e]
        rhs += [angle, angle]
    if limit is not None:
        e = np.eye(n)[list(idx).index(out)]
        rows += [e, -e]
        rhs += [limit[1], -limit[0]]
    X = Polytope(np.array(rows).reshape(-1, n), rhs)
    KX = Polytope(np.vstack([K, -K]), [hi, -lo])
    return X, X.intersect(KX)


def design(p: LinearMotorSpec, key: str) -> dict:
    """Per-subsystem synthesis from a parsed spec ``p``."""
    af = p.af
    xs, us = rb.trim(af)
    A, B = rb.linearize(af, xs, us)
    T = rb.input_matrix(af)
    lo, hi = input_bounds(af, p.input_share, key)
    # the MPC enforces the tightened bound so that the nonlinear plant keeps the real one
    angle = np.deg2rad(p.angle_limit_deg - p.angle_tightening_deg)
    subs, cert = {}, {}
    for s, (Ac, Bc, Cc) in rb.decompose(A, B, T).items():
        j = rb.SUBSYSTEMS[s][1]
        Ad, Bd, Cd = rb.discretize(Ac, Bc, Cc, p.Ts)
        scale = max(-lo[j], hi[j])
        Q, R = p.Q[s], p.R[s] / scale ** 2          # R on the normalized input
        K, P = dlqr(Ad, Bd, Q, R)
        rho = float(max(abs(np.linalg.eigvals(Ad + Bd @ K))))
        X, XU = constraint_polytope(s, K, lo[j], hi[j], angle, p.output_limits.get(s))
        tic = time.perf_counter()
        try:
            omega, iters = max_invariant_set(Ad + Bd @ K, XU, max_iter=p.max_iterations,
                                             key=f"{key}.terminal_set.{s}")
        except NotConvergedError as exc:                 # name the recipe key that sets the cap
            rest = str(exc).split(": ", 1)[1]
            raise NotConvergedError(f"{key}.max_iterations = {p.max_iterations}: for the "
                                    f"terminal set of subsystem {s}, {rest}") from None
        elapsed = time.perf_counter() - tic
        verts = omega.vertices()
        AK = Ad + Bd @ K
        lp_margin = invariance_margin_lp(AK, omega)
        samp = invariance_by_sampling(AK, omega, p.samples, seed=p.seed)
        _, adm_margin = omega.subset_of(XU, tol=SET_TOL)
        subs[s] = {"states": [rb.STATE_NAMES[i] for i in rb.SUBSYSTEMS[s][0]],
                   "input": rb.VIRTUAL_INPUTS[j], "output": rb.STATE_NAMES[rb.SUBSYSTEMS[s][2]],
                   "A": Ad, "B": Bd, "C": Cd, "Q": Q, "R": R, "K": K, "P": P,
                   "input_scale": scale, "input_bounds": [lo[j], hi[j]],
                   "state_constraints": X.to_dict(),
                   "closed_loop_spectral_radius": rho,
                   "terminal_set": {**omega.to_dict(), "n_rows": omega.n_rows,
                                    "vertex_count": int(verts.shape[0]), "iterations": iters,
                                    "compute_time_s": elapsed,
                                    "volume": omega.volume() if verts.shape[0] else 0.0}}
        # tolerances: those of the LP / sampling / subset tests (1e-9), stated and included
        cert[s] = {"invariance_lp": check(lp_margin, tolerance=SET_TOL, lps=omega.n_rows),
                   "invariance_sampling": check(samp["margin"], tolerance=SET_TOL,
                                                samples=samp["samples"],
                                                violations=samp["violations"], seed=p.seed),
                   "admissible": check(adm_margin, tolerance=SET_TOL)}
    mm = motor_margin(af, lo, hi)
    cert["motor_limits"] = check(mm, tolerance=MOTOR_TOL)
    finish_certificate(cert)
    return {"trim": {"u_s": us, "v_s": T @ us}, "T": T, "subsystems": subs, "certificate": cert}


def artifact_header(p: MotorSpec, kind: str, **values) -> dict:
    """The keys every motor artifact starts with; ``values`` gives those ``p`` does not hold."""
    af = p.af
    get = (lambda k: values[k] if k in values else getattr(p, k))
    return {"name": p.name, "type": kind, "level": "motor",
            "airframe": {"name": af.name, "spec": p.airframe, "mass": af.mass,
                         "inertia": list(af.inertia), "arm_length": af.arm_length, "k_F": af.k_F,
                         "k_M": af.k_M, "u_min": af.u_min, "u_max": af.u_max,
                         "configuration": af.configuration, "spin": list(af.spin), "g": af.g,
                         "source": af.source},
            "u_min": [af.u_min] * 4, "u_max": [af.u_max] * 4,     # per motor, for the metrics
            "Ts": p.Ts, "N": p.N, "angle_limit_deg": p.angle_limit_deg,
            "angle_tightening_deg": get("angle_tightening_deg"),
            "input_share": get("input_share"), "heading_frame": get("heading_frame"),
            "solver": p.solver,
            "output_limits": {k: v.tolist() for k, v in get("output_limits").items()}}


def airframe_of(artifact: dict) -> rb.Airframe:
    """The airframe recorded in an artifact (rebuilt from its stored numbers)."""
    a = artifact["airframe"]
    return rb.Airframe(name=a["name"], mass=a["mass"], inertia=tuple(a["inertia"]),
                       arm_length=a["arm_length"], k_F=a["k_F"], k_M=a["k_M"], u_min=a["u_min"],
                       u_max=a["u_max"], configuration=a["configuration"],
                       spin=tuple(a["spin"]), g=a["g"], source=a.get("source", ""))


def synthesize_linear(spec: LinearMotorSpec, key: str, kind: str) -> dict:
    """Design and assemble the YAML-ready artifact of a linear motor-level MPC."""
    d = design(spec, key)
    if not d["certificate"]["passed"]:
        raise SynthesisError(f"{key}: the terminal-set certificate failed: "
                             f"{_first_failure(d['certificate'])}")
    art = artifact_header(spec, kind)
    art.update(d)
    return plain(art)


GUARANTEE = ("Per subsystem, the terminal set is invariant under the LQR loop (one LP per row "
             "and seeded sampling) and admissible for the state and input constraints, and every "
             "input box keeps all four motors inside [u_min, u_max]: with the LQR terminal cost, "
             "each linear MPC is recursively feasible and stabilizing for its linear model.")


def finish_certificate(cert: dict) -> dict:
    """Add the flat ``checks`` table ({'<subsystem>.<check>': {passed, margin, ...}}), ``passed``
    and ``guarantee`` to a motor-level certificate holding per-subsystem blocks."""
    keep = ("passed", "margin", "value", "tolerance", "gating")
    checks = {}
    for s in SUBS:
        for k, v in cert[s].items():
            checks[f"{s}.{k}"] = {f: v[f] for f in keep if f in v}
    for k in ("motor_limits", "observer"):
        if k in cert:
            checks[k] = {f: cert[k][f] for f in keep if f in cert[k]}
    cert.update(certificate(checks, GUARANTEE))
    return cert


def _first_failure(cert):
    for s in SUBS:
        for k, v in cert[s].items():
            if not v["passed"]:
                return f"{s}.{k} (margin {v.get('margin', float('nan')):.3g})"
    return f"motor_limits (margin {cert['motor_limits']['margin']:.3g})"


def motor_constraints(artifact: dict) -> Constraints:
    """What a motor-level controller's artifact states and metrics count: every motor inside
    [u_min, u_max] and |roll|, |pitch| (the rigid body's alpha, beta) within angle_limit_deg."""
    lim = float(np.deg2rad(artifact["angle_limit_deg"]))
    return Constraints(np.asarray(artifact["u_min"], float), np.asarray(artifact["u_max"], float),
                       None, {"alpha": (-lim, lim), "beta": (-lim, lim)})


def motor_figures(artifacts: dict, traces: dict) -> list:
    """The motor families' report figures (:mod:`quadsyn.controllers.motor_figures`, imported
    here so that importing the controllers does not import matplotlib)."""
    from .motor_figures import figures
    return figures(artifacts, traces)


# -- artifacts --------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class MotorArtifact(ArtifactSpec):
    """What every motor-level artifact holds: the airframe, limits, sampling and trim."""

    airframe: dict = required(block(), doc="the airframe's parameters")
    u_min: list = required(array((4,)), doc="motor command lower bounds")
    u_max: list = required(array((4,)), doc="motor command upper bounds")
    Ts: float = required(period_check, doc="sampling (control) period [s]")
    N: int = required(integer(minimum=1, maximum=500), doc="prediction steps")
    angle_limit_deg: float = required(_angle_limit, doc="tilt limit [deg]")
    angle_tightening_deg: float = required(number(nonnegative=True), doc="its tightening [deg]")
    input_share: dict = required(block(), doc="each virtual input's share of the motor range")
    heading_frame: bool = required(flag(), doc="subsystems in the heading frame")
    solver: str = required(text(), doc="the QP or NLP solver")
    output_limits: dict = required(block(), doc="limits on the outputs")
    trim: dict = required(block(), doc="hover trim")


@dataclass(frozen=True, kw_only=True)
class LinearMotorArtifact(MotorArtifact):
    """``linear_mpc``'s YAML: the decoupled subsystems with their weights and invariant sets."""

    T: list = required(array((4, 4)), doc="virtual inputs to motor commands")
    subsystems: dict = required(block(), doc="per subsystem: model, weights, sets")


def period(artifact: dict) -> float:
    """The sampling period ``Ts``."""
    return float(artifact["Ts"])
