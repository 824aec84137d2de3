"""``type: lyapunov_nmpc``: the spec, synthesis and certificate of the Lyapunov-constrained NMPC
(Drones 2023, eq. 34-44); the controller it builds is
:class:`quadsyn.controllers.lyapunov_nmpc_controller.LyapunovNMPC` (the method is described
there).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..certificates import certificate, check
from ..checks import check_float, check_vector
from ..errors import RecipeError
from ..models.velocity import STATE_NAMES, VelocityModel
from ..spec import (
    Spec,
    TypedSpec,
    choice,
    described,
    identifier,
    integer,
    keyed,
    nested,
    number,
    option,
    optional,
    required,
    text,
    vector,
)
from .artifact import ArtifactSpec, gains, kept, period_check, velocity_model
from .base import Constraints, Family, LoadContext, SynthesisContext, input_constraints, register
from .baseline import PERIOD
from .lyapunov_nmpc_controller import HESSIAN_REFRESH, LyapunovNMPC


# -- spec and synthesis ------------------------------------------------------------------------
@described('vector of 4', 'each > 0')
def _rate_limit(value, key):
    du = check_vector(value, key, 4)
    if np.any(du <= 0):
        raise RecipeError(f"{key} should be positive (a rate limit per control step) "
                          f"but is {du.tolist()}")
    return du


def _require_decoupled(model: VelocityModel, key: str) -> None:
    """Refuse a model with point-of-interest offsets: the OCP, the Lyapunov half-space and the
    compiled step data are built on the decoupled model (M and C diagonal)."""
    found = ", ".join(f"{k} = {getattr(model, k):g}" for k in ("dx", "dy") if getattr(model, k))
    if found:
        raise RecipeError(f"{key}: lyapunov_nmpc needs point-of-interest offsets 0 (it is built "
                          f"on the decoupled model) but the model has {found} (from vehicle.dx, "
                          "vehicle.dy or the model file's point_of_interest)")


@described('vector of 2', 'lower < upper')
def _bound_pair(value, key):
    lo_b, hi_b = check_vector(value, key, 2)
    if lo_b >= hi_b:
        raise RecipeError(f"{key}: lower bound {lo_b:g} is not below upper bound {hi_b:g}")
    return [float(lo_b), float(hi_b)]


@described('float', '>= 0, < 1')
def _rho(value, key):
    rho = check_float(value, key, nonnegative=True)
    if rho >= 1:
        raise RecipeError(f"{key} should be in [0, 1) but is {rho:g}")
    return rho


@dataclass(frozen=True)
class LyapunovSpec(Spec):
    """``lyapunov:``: the auxiliary dynamic-compensation loop whose decrease the NMPC keeps."""

    auxiliary: str = required(identifier(),
                              doc="the dynamic_compensation controller whose Lyapunov decrease is "
                                  "kept")
    gamma: np.ndarray = option(vector(4, positive=True), np.ones(4),
                               doc="diagonal weight Gamma of the Lyapunov function")
    rho: float = option(_rho, 0.0,
                        doc="decrease rate demanded relative to the auxiliary law, in [0, 1)")
    form: str = option(choice("per_axis", "sum"), "per_axis",
                       doc="one constraint per axis or one on the sum")


@dataclass(frozen=True)
class LyapunovNmpcSpec(TypedSpec):
    """``type: lyapunov_nmpc`` (eq. 34-44). ``period_s``, ``Q_terminal`` and ``time_budget_s``
    default to one shooting interval, ``Q`` and one period (resolved by :meth:`check`)."""

    name: str = required(identifier(), doc="the controller's name (artifact file name)")
    horizon_s: float = required(number(positive=True, maximum=60.0,
                                       why="s; a prediction horizon of a minute at most"),
                                doc="prediction horizon", unit="s")
    steps: int = required(integer(minimum=1, maximum=500, why="shooting intervals"),
                          doc="shooting intervals over the horizon")
    Q: np.ndarray = required(vector(4, nonnegative=True),
                             doc="weight on the pose error (x, y, z, psi)")
    R: np.ndarray = required(vector(4, positive=True), doc="weight on the command mu_ref")
    u_min: np.ndarray = required(vector(4), doc="lower bound on mu_ref", unit="m/s, rad/s")
    u_max: np.ndarray = required(vector(4), doc="upper bound on mu_ref", unit="m/s, rad/s")
    Q_terminal: np.ndarray | None = option(optional(vector(4, nonnegative=True)), None,
                                           doc="terminal weight on the pose error (null: Q)")
    du_max: np.ndarray | None = option(optional(_rate_limit), None,
                                       doc="bound on the change of mu_ref per control "
                                           "step", unit="m/s, rad/s")
    input_cost: str = option(choice("feedforward", "absolute"), "feedforward",
                             doc="R weighs the command's deviation from feedforward, or its "
                                 "absolute value")
    lyapunov: LyapunovSpec | None = option(optional(nested(LyapunovSpec)), None,
                                           doc="the Lyapunov constraint against an auxiliary "
                                               "controller")
    solver: str = option(choice("fast", "ipopt"), "fast", doc="fast (SQP) or ipopt")
    time_budget_s: float | None = option(optional(number(positive=True)), None,
                                         doc="solver time per step (null: one period)", unit="s")
    deadline: str = option(choice("iterations", "realtime"), "iterations",
                           doc="stop the solver by iteration count or by wall-clock time")
    state_bounds: dict = option(optional(keyed(STATE_NAMES, _bound_pair)), {},
                                doc="[lower, upper] per predicted state")
    period_s: float | None = option(optional(PERIOD), None,
                                    doc="control period (null: one shooting interval)", unit="s")
    hessian_refresh: int = option(integer(minimum=1, maximum=1000,
                                          why="control steps between condensed Hessians"),
                                  HESSIAN_REFRESH,
                                  doc="control steps between condensed Hessian updates")

    def check(self, key: str, ctx: LoadContext | None):
        h = self.horizon_s / self.steps
        if h < 1e-3:
            raise RecipeError(f"{key}: horizon_s / steps = {h:g} s is shorter than a shooting "
                              "interval can be (1 ms)")
        period = h if self.period_s is None else self.period_s
        if self.horizon_s < period:
            raise RecipeError(f"{key}.horizon_s = {self.horizon_s:g} is shorter than one control "
                              f"period (period_s = {period:g})")
        q = period / h
        if abs(q - round(q)) > 1e-6:
            raise RecipeError(f"{key}.period_s = {period:g} should be a whole number of shooting "
                              f"intervals (horizon_s / steps = {h:g})")
        if np.any(self.u_min >= self.u_max):
            j = int(np.argmax(self.u_min >= self.u_max))
            raise RecipeError(f"{key}: u_min[{j}] = {self.u_min[j]:g} is not below u_max[{j}] = "
                              f"{self.u_max[j]:g}")
        found = ", ".join(f"{k} = {getattr(ctx, k):g}" for k in ("dx", "dy")
                          if ctx is not None and getattr(ctx, k))
        if found:                                 # the vehicle alone decides it: refuse now
            raise RecipeError(f"{key}: lyapunov_nmpc needs point-of-interest offsets 0 (it is "
                              f"built on the decoupled model) but vehicle has {found}")
        aux = self.lyapunov.auxiliary if self.lyapunov is not None else None
        if ctx is not None and aux is not None and ctx.earlier.get(aux) != "dynamic_compensation":
            raise RecipeError(f"{key}.lyapunov.auxiliary: '{aux}' is not a dynamic_compensation "
                              "controller listed before it")
        return self.replace(
            period_s=period, state_bounds=dict(self.state_bounds or {}),
            Q_terminal=self.Q.copy() if self.Q_terminal is None else self.Q_terminal,
            time_budget_s=period if self.time_budget_s is None else self.time_budget_s)


GUARANTEE = (
    "Every applied input makes V = 1/2 sum Gamma_j mu_tilde_j^2 of the auxiliary "
    "dynamic-compensation loop decrease at least (1 - rho) times as fast as the "
    "auxiliary controller would (V_dot <= -(1 - rho) mu_tilde' Gamma K4 "
    "tanh(K4^-1 K3 mu_tilde) <= 0), so the closed loop inherits the auxiliary "
    "loop's Lyapunov decrease; with the per-axis form, every axis' share "
    "V_j = 1/2 Gamma_j mu_tilde_j^2 also ends the control period (Euler step of "
    "the held input) no higher than under the auxiliary input, so an axis at "
    "mu_tilde_j = 0 is held at the auxiliary input. Assumes: auxiliary gains and Gamma positive "
    "definite; the identified model exact (delays included); the auxiliary "
    "input inside the bounds and rate limits (where it is not, the bound is "
    "relaxed to what the saturated auxiliary input achieves and the step is "
    "counted as lyapunov_relaxed); a failed or late solve falls back to the "
    "saturated auxiliary input.")
NO_LYAPUNOV = "No Lyapunov constraint: stability rests on the horizon and terminal cost only."


def synthesize(spec: LyapunovNmpcSpec, ctx: SynthesisContext) -> dict:
    """The artifact of a parsed spec on the context's model (checks on the model here)."""
    key, model = ctx.key, ctx.model
    if model is None:
        raise RecipeError(f"{key}: a velocity-level controller needs a model: pass --model, set "
                          "the recipe's model key, or run identify first")
    _require_decoupled(model, key)
    if np.any(model.M_diagonal <= 0):
        raise RecipeError(f"{key}: the model's M is not positive (p1, p3, p5, p8)")
    s = spec
    out = {"name": s.name, "type": "lyapunov_nmpc", "level": "velocity",
           "horizon_s": s.horizon_s, "steps": s.steps, "period_s": s.period_s,
           "Q": s.Q.tolist(), "R": s.R.tolist(), "Q_terminal": s.Q_terminal.tolist(),
           "u_min": s.u_min.tolist(), "u_max": s.u_max.tolist(),
           "du_max": None if s.du_max is None else s.du_max.tolist(),
           "input_cost": s.input_cost, "solver": s.solver, "time_budget_s": s.time_budget_s,
           "deadline": s.deadline, "state_bounds": dict(s.state_bounds),
           "hessian_refresh": s.hessian_refresh,
           "delay_handling": "state augmented with the commands in flight; intervals split at "
                             "their arrival (exact for any delay)",
           "model": model.to_dict()}
    checks = {"u_bounds_consistent": check(np.min(s.u_max - s.u_min))}
    if s.lyapunov is not None:
        lyap = s.lyapunov
        aux = ctx.artifacts.get(lyap.auxiliary)
        if aux is None or aux.get("type") != "dynamic_compensation":
            raise RecipeError(f"{key}.lyapunov.auxiliary: '{lyap.auxiliary}' is not a "
                              "dynamic_compensation controller listed before it")
        flown = {k: aux[k] for k, default in (("damping", "measured"), ("law_model", None),
                                              ("command_derivative", "exact"))
                 if aux.get(k, default) != default}
        if flown:
            k = next(iter(flown))
            raise RecipeError(f"{key}.lyapunov.auxiliary: '{lyap.auxiliary}' has {k}: "
                              f"{flown[k]!r}; the Lyapunov half-space is derived for eq. 29-30 "
                              "as printed (damping measured, no law_model, command_derivative "
                              "exact)")
        out["lyapunov"] = {"auxiliary": lyap.auxiliary, "gamma": lyap.gamma.tolist(),
                           "rho": lyap.rho, "form": lyap.form, "K1": aux["K1"], "K2": aux["K2"],
                           "K3": aux["K3"], "K4": aux["K4"]}
        for g in ("K1", "K2", "K3", "K4"):
            checks[f"auxiliary_{g}_positive_definite"] = check(min(aux[g]))
        checks["gamma_positive_definite"] = check(lyap.gamma.min())
    out["certificate"] = certificate(checks, GUARANTEE if s.lyapunov is not None
                                     else NO_LYAPUNOV)
    return out


def build(artifact: dict) -> LyapunovNMPC:
    model = VelocityModel.from_dict(artifact["model"], f"controller {artifact['name']}")
    lyap = artifact.get("lyapunov")
    if lyap is not None:
        lyap = {k: (np.asarray(v, float) if k not in ("auxiliary", "form") else v)
                for k, v in lyap.items()}
        lyap["rho"] = float(lyap["rho"])
    return LyapunovNMPC(artifact["name"], model, horizon_s=artifact["horizon_s"],
                        steps=artifact["steps"], Q=artifact["Q"], R=artifact["R"],
                        Q_terminal=artifact["Q_terminal"], u_min=artifact["u_min"],
                        u_max=artifact["u_max"], du_max=artifact["du_max"],
                        input_cost=artifact["input_cost"], lyapunov=lyap,
                        solver=artifact["solver"], time_budget_s=artifact["time_budget_s"],
                        state_bounds=artifact.get("state_bounds"),
                        period_s=artifact.get("period_s"),
                        deadline=artifact.get("deadline", "iterations"),
                        # artifacts from before the key ran the plain RTI
                        hessian_refresh=artifact.get("hessian_refresh", 1))


def constraints(artifact: dict) -> Constraints:
    """What the OCP enforces and metrics count: input bounds (41), the rate limit between
    control steps (40) and the bounds on named states (43)."""
    given = input_constraints(artifact)
    given_bounds = artifact.get("state_bounds") or {}
    bounds = {k: (float(v[0]), float(v[1])) for k, v in given_bounds.items()}
    return Constraints(given.u_min, given.u_max, given.du_max, bounds)


@dataclass(frozen=True)
class LyapunovArtifactBlock(Spec):
    """The artifact's ``lyapunov:`` block: the auxiliary law's gains copied in."""

    auxiliary: str = required(identifier(), doc="the dynamic_compensation controller")
    gamma: list = required(gains(), doc="the weights Gamma of V")
    rho: float = required(_rho, doc="the decrease relaxation, in [0, 1)")
    form: str = required(choice("per_axis", "sum"), doc="one constraint per axis, or on V")
    K1: list = required(gains(), doc="the auxiliary's K1")
    K2: list = required(gains(), doc="the auxiliary's K2")
    K3: list = required(gains(), doc="the auxiliary's K3")
    K4: list = required(gains(), doc="the auxiliary's K4")


def _bounds(v, k):
    keyed(STATE_NAMES, _bound_pair)(v, k)
    return v


@dataclass(frozen=True, kw_only=True)
class LyapunovNmpcArtifact(ArtifactSpec):
    """``lyapunov_nmpc``'s YAML: the OCP of eq. 34-44 and the model it predicts with."""

    horizon_s: float = required(number(positive=True, maximum=60.0), doc="horizon [s]")
    steps: int = required(integer(minimum=1, maximum=500), doc="shooting intervals")
    period_s: float | None = option(optional(period_check), None,
                                    doc="control period [s] (absent: one interval)")
    Q: list = required(kept(vector(4, nonnegative=True)), doc="tracking weight")
    R: list = required(kept(vector(4, positive=True)), doc="input weight")
    Q_terminal: list = required(kept(vector(4, nonnegative=True)), doc="terminal weight")
    u_min: list = required(kept(vector(4)), doc="input lower bound [m/s, rad/s]")
    u_max: list = required(kept(vector(4)), doc="input upper bound [m/s, rad/s]")
    du_max: list | None = required(optional(kept(_rate_limit)), doc="rate limit per step")
    input_cost: str = required(choice("feedforward", "absolute"), doc="what R weighs")
    solver: str = required(choice("fast", "ipopt"), doc="the NLP solver")
    time_budget_s: float = required(number(positive=True), doc="solve-time budget [s]")
    deadline: str = option(choice("iterations", "realtime"), "iterations",
                           doc="how the budget is enforced")
    state_bounds: dict | None = option(optional(_bounds), None, doc="bounds on named states")
    hessian_refresh: int = option(integer(minimum=1, maximum=1000), 1,
                                  doc="control steps between condensed Hessians")
    delay_handling: str | None = option(optional(text()), None, doc="how delays are handled")
    lyapunov: LyapunovArtifactBlock | None = option(optional(kept(
        nested(LyapunovArtifactBlock))), None, doc="the Lyapunov constraint's block")
    model: dict = required(velocity_model, doc="the identified velocity model")

    def check(self, key, ctx):
        where = key.removesuffix(":")
        lo, hi = np.asarray(self.u_min, float), np.asarray(self.u_max, float)
        if np.any(lo >= hi):
            j = int(np.argmax(lo >= hi))
            raise RecipeError(f"{where}: u_min[{j}] = {lo[j]:g} is not below u_max[{j}] = "
                              f"{hi[j]:g}")


def period(artifact: dict) -> float:
    """``period_s``, or one shooting interval for artifacts written before the key."""
    if artifact.get("period_s") is not None:
        return float(artifact["period_s"])
    return float(artifact["horizon_s"]) / int(artifact["steps"])


def export(artifact, controller, folder):
    from ..export.nmpc import export_nmpc
    return export_nmpc(artifact, controller, folder)


register(Family("lyapunov_nmpc", "velocity", LyapunovNmpcSpec, synthesize, build,
                artifact=LyapunovNmpcArtifact, period=period, export=export, needs_model=True,
                constraints=constraints))
