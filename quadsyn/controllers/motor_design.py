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

import numpy as np
from scipy.linalg import solve_discrete_are

from ..artifacts import plain  # noqa: F401  (re-exported for the motor family)
from ..checks import check_choice, check_float, check_int, check_keys, check_vector, check_weight
from ..errors import RecipeError, SynthesisError
from ..models import rigid_body as rb
from ..sets.invariant import (
    NotConvergedError,
    invariance_by_sampling,
    invariance_margin_lp,
    max_invariant_set,
)
from ..sets.polytope import Polytope
from .base import Constraints

SUBS = ("x", "y", "z", "yaw")
DEFAULT_Q = {"x": [1.0, 20.0, 2.0, 5.0], "y": [1.0, 20.0, 2.0, 5.0], "z": [2.0, 10.0],
             "yaw": [1.0, 10.0]}
DEFAULT_R = {"x": 1.0, "y": 1.0, "z": 1.0, "yaw": 1.0}
COMMON_KEYS = ("name", "type", "airframe", "Ts", "N", "Q", "R", "angle_limit_deg",
               "angle_tightening_deg", "input_share",
               "output_limits", "heading_frame", "solver", "max_iterations", "samples", "seed")
SOLVERS = ("daqp", "qrqp", "osqp", "hpipm", "proxqp", "qpoases")


def default_shares(af: rb.Airframe) -> dict:
    w = 0.3 if af.configuration == "plus" else 0.15
    return {"F": 0.5, "M_alpha": w, "M_beta": w, "M_gamma": 0.2}


def parse_common(spec: dict, key: str, extra_keys=()) -> dict:
    """Validate the keys every motor-level linear controller shares; return clean values."""
    spec = check_keys(spec, key, COMMON_KEYS + tuple(extra_keys), required=("name", "type"))
    af = rb.airframe_from_spec(spec.get("airframe", "default"), f"{key}.airframe")
    rb.trim(af, key=f"{key}.airframe")                  # refuse an airframe that cannot hover
    out = {"name": str(spec["name"]), "type": spec["type"], "airframe": af,
           "airframe_spec": spec.get("airframe", "default"),
           "Ts": check_float(spec.get("Ts", 0.2), f"{key}.Ts", positive=True),
           "N": check_int(spec.get("N", 20), f"{key}.N", minimum=1),
           "angle_limit_deg": check_float(spec.get("angle_limit_deg", 2.0),
                                          f"{key}.angle_limit_deg", positive=True),
           "heading_frame": spec.get("heading_frame", True),
           "solver": check_choice(spec.get("solver", "daqp"), f"{key}.solver", SOLVERS),
           "max_iterations": check_int(spec.get("max_iterations", 100), f"{key}.max_iterations",
                                       minimum=1),
           "samples": check_int(spec.get("samples", 2000), f"{key}.samples", minimum=0),
           "seed": check_int(spec.get("seed", 0), f"{key}.seed")}
    out["angle_tightening_deg"] = check_float(spec.get("angle_tightening_deg", 0.2),
                                              f"{key}.angle_tightening_deg", nonnegative=True)
    if out["angle_tightening_deg"] >= out["angle_limit_deg"]:
        raise RecipeError(f"{key}.angle_tightening_deg ({out['angle_tightening_deg']:g}) should "
                          f"be below angle_limit_deg ({out['angle_limit_deg']:g})")
    if not isinstance(out["heading_frame"], bool):
        raise RecipeError(f"{key}.heading_frame should be true or false")
    if out["angle_limit_deg"] >= 90:
        raise RecipeError(f"{key}.angle_limit_deg should be below 90 but is "
                          f"{out['angle_limit_deg']:g}")
    sizes = {s: len(rb.SUBSYSTEMS[s][0]) for s in SUBS}
    for name, default, is_q in (("Q", DEFAULT_Q, True), ("R", DEFAULT_R, False)):
        given = check_keys(spec.get(name, {}), f"{key}.{name}", SUBS)
        out[name] = {s: check_weight(given.get(s, default[s]), f"{key}.{name}.{s}",
                                     sizes[s] if is_q else 1, positive=not is_q) for s in SUBS}
    shares = default_shares(af)
    given = check_keys(spec.get("input_share", {}), f"{key}.input_share", rb.VIRTUAL_INPUTS)
    for k, v in given.items():
        shares[k] = check_float(v, f"{key}.input_share.{k}", positive=True)
    out["input_share"] = shares
    limits = check_keys(spec.get("output_limits", {}), f"{key}.output_limits", SUBS)
    out["output_limits"] = {}
    for s, v in limits.items():
        lim = check_vector(v, f"{key}.output_limits.{s}", 2)
        if not lim[0] < lim[1]:
            raise RecipeError(f"{key}.output_limits.{s} should be [lower, upper] with lower < "
                              f"upper but is {lim.tolist()}")
        if not lim[0] < 0 < lim[1]:
            o = rb.STATE_NAMES[rb.SUBSYSTEMS[s][2]]
            raise SynthesisError(
                f"{key}.output_limits.{s} = [{lim[0]:g}, {lim[1]:g}] leaves no invariant terminal "
                f"set: the terminal set is the maximal invariant set of the LQR loop around hover "
                f"at {o} = 0, which these limits exclude (they need lower < 0 < upper)")
        out["output_limits"][s] = lim
    return out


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


def design(p: dict, key: str) -> dict:
    """Per-subsystem synthesis from parsed values ``p`` (see :func:`parse_common`)."""
    af = p["airframe"]
    xs, us = rb.trim(af)
    A, B = rb.linearize(af, xs, us)
    T = rb.input_matrix(af)
    lo, hi = input_bounds(af, p["input_share"], key)
    # the MPC enforces the tightened bound so that the nonlinear plant keeps the real one
    angle = np.deg2rad(p["angle_limit_deg"] - p["angle_tightening_deg"])
    subs, cert = {}, {}
    for s, (Ac, Bc, Cc) in rb.decompose(A, B, T).items():
        j = rb.SUBSYSTEMS[s][1]
        Ad, Bd, Cd = rb.discretize(Ac, Bc, Cc, p["Ts"])
        scale = max(-lo[j], hi[j])
        Q, R = p["Q"][s], p["R"][s] / scale ** 2          # R on the normalized input
        K, P = dlqr(Ad, Bd, Q, R)
        rho = float(max(abs(np.linalg.eigvals(Ad + Bd @ K))))
        X, XU = constraint_polytope(s, K, lo[j], hi[j], angle, p["output_limits"].get(s))
        tic = time.perf_counter()
        try:
            omega, iters = max_invariant_set(Ad + Bd @ K, XU, max_iter=p["max_iterations"],
                                             key=f"{key}.terminal_set.{s}")
        except NotConvergedError as exc:                 # name the recipe key that sets the cap
            rest = str(exc).split(": ", 1)[1]
            raise NotConvergedError(f"{key}.max_iterations = {p['max_iterations']}: for the "
                                    f"terminal set of subsystem {s}, {rest}") from None
        elapsed = time.perf_counter() - tic
        verts = omega.vertices()
        AK = Ad + Bd @ K
        lp_margin = invariance_margin_lp(AK, omega)
        samp = invariance_by_sampling(AK, omega, p["samples"], seed=p["seed"])
        adm_inside, adm_margin = omega.subset_of(XU)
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
        cert[s] = {"invariance_lp": {"passed": lp_margin >= -1e-9, "margin": lp_margin,
                                     "lps": omega.n_rows},
                   "invariance_sampling": {**samp, "passed": samp["violations"] == 0,
                                           "seed": p["seed"]},
                   "admissible": {"passed": adm_inside, "margin": adm_margin}}
    mm = motor_margin(af, lo, hi)
    cert["motor_limits"] = {"passed": mm >= -1e-12, "margin": mm}
    finish_certificate(cert)
    return {"trim": {"u_s": us, "v_s": T @ us}, "T": T, "subsystems": subs, "certificate": cert}


def artifact_header(p: dict) -> dict:
    af = p["airframe"]
    return {"name": p["name"], "type": p["type"], "level": "motor",
            "airframe": {"name": af.name, "spec": p["airframe_spec"], "mass": af.mass,
                         "inertia": list(af.inertia), "arm_length": af.arm_length, "k_F": af.k_F,
                         "k_M": af.k_M, "u_min": af.u_min, "u_max": af.u_max,
                         "configuration": af.configuration, "spin": list(af.spin), "g": af.g,
                         "source": af.source},
            "u_min": [af.u_min] * 4, "u_max": [af.u_max] * 4,     # per motor, for the metrics
            "Ts": p["Ts"], "N": p["N"], "angle_limit_deg": p["angle_limit_deg"],
            "angle_tightening_deg": p["angle_tightening_deg"],
            "input_share": p["input_share"], "heading_frame": p["heading_frame"],
            "solver": p["solver"],
            "output_limits": {k: v.tolist() for k, v in p["output_limits"].items()}}


def airframe_of(artifact: dict) -> rb.Airframe:
    """The airframe recorded in an artifact (rebuilt from its stored numbers)."""
    a = artifact["airframe"]
    return rb.Airframe(name=a["name"], mass=a["mass"], inertia=tuple(a["inertia"]),
                       arm_length=a["arm_length"], k_F=a["k_F"], k_M=a["k_M"], u_min=a["u_min"],
                       u_max=a["u_max"], configuration=a["configuration"],
                       spin=tuple(a["spin"]), g=a["g"], source=a.get("source", ""))


def synthesize_linear(spec: dict, key: str, extra_keys=()) -> tuple[dict, dict]:
    """Parse, design and assemble the YAML-ready artifact; returns (artifact, parsed)."""
    if not isinstance(spec, dict):
        raise RecipeError(f"{key} should be a mapping")
    p = parse_common(spec, key, extra_keys)
    d = design(p, key)
    if not d["certificate"]["passed"]:
        raise SynthesisError(f"{key}: the terminal-set certificate failed: "
                             f"{_first_failure(d['certificate'])}")
    art = artifact_header(p)
    art.update(d)
    return plain(art), p


GUARANTEE = ("Per subsystem, the terminal set is invariant under the LQR loop (one LP per row "
             "and seeded sampling) and admissible for the state and input constraints, and every "
             "input box keeps all four motors inside [u_min, u_max]: with the LQR terminal cost, "
             "each linear MPC is recursively feasible and stabilizing for its linear model.")


def finish_certificate(cert: dict) -> dict:
    """Add the flat ``checks`` table ({'<subsystem>.<check>': {passed, margin}}), ``passed`` and
    ``guarantee`` to a motor-level certificate holding per-subsystem blocks."""
    checks = {}
    for s in SUBS:
        for k, v in cert[s].items():
            checks[f"{s}.{k}"] = {"passed": bool(v["passed"]), "margin": v.get("margin")}
    for k in ("motor_limits", "observer"):
        if k in cert:
            checks[k] = {"passed": bool(cert[k]["passed"]),
                         "margin": cert[k].get("margin", cert[k].get("spectral_radius"))}
    cert["checks"] = checks
    cert["passed"] = all(c["passed"] for c in checks.values())
    cert["guarantee"] = GUARANTEE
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
    """The motor families' report figures (:mod:`quadsyn.report.motor_figures`, imported
    here so that importing the controllers does not import matplotlib)."""
    from ..report.motor_figures import figures
    return figures(artifacts, traces)
