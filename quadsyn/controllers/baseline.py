"""Kinematic (eq. 25) and dynamic-compensation (eq. 29-30) controllers, with delay compensation.

Both laws of the paper ignore the vehicle's input delay. With ``delay_compensation: predict``
(the default) the law for axis j is evaluated on the state predicted at t + tau_j from the
commands already sent (:mod:`quadsyn.controllers.delay`) and on the reference at t + tau_j, so
the command acts when it arrives.

For the decoupled model (offsets zero) a step is one call of a CasADi Function that holds the
prediction and the law (:mod:`quadsyn.controllers.step_functions`, run in CasADi's virtual
machine on fixed buffers); a model with point-of-interest offsets takes the numpy laws of
:mod:`quadsyn.controllers.laws` with the RK4 prediction.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..certificates import certificate, check
from ..checks import check_vector, short
from ..errors import RecipeError
from ..models.velocity import VelocityModel
from ..spec import (
    Spec,
    TypedSpec,
    choice,
    described,
    identifier,
    nested,
    number,
    option,
    optional,
    required,
    vector,
)
from .artifact import ArtifactSpec, gains, kept, period_check, velocity_model
from .base import Family, LoadContext, SynthesisContext, closed_form_diagnostics, register
from .delay import DelayPredictor
from .laws import (
    backward_difference,
    dynamic_compensation_law,
    kinematic_law,
    kinematic_law_rate,
)
from .period import PERIOD_RANGE_S, PERIOD_WHY
from .solver_cache import bind
from .step_functions import build_baseline_step

DEFAULT_PERIOD = 1.0 / 30.0   # the M100 SDK loop of the paper's flights
PERIOD = number(positive=True, minimum=PERIOD_RANGE_S[0], maximum=PERIOD_RANGE_S[1],  # a period
                why=PERIOD_WHY)
_DIAG = np.arange(4)


class _Baseline:
    """Shared plumbing: sampling period, command history, delay prediction, the step function."""

    level = "velocity"

    def __init__(self, name: str, model: VelocityModel, period: float, predict: bool,
                 gains: tuple, law: Mapping | None = None):
        self.name, self.model, self.period = name, model, float(period)
        self.predict = predict and bool(np.any(model.delay_s > 0))
        self.predictor = DelayPredictor(model, self.period) if self.predict else None
        self._offsets = (model.dx, model.dy)
        self.tau = model.delay_s.copy() if self.predict else np.zeros(4)
        self.diagnostics: dict = {}
        self.history = np.zeros((self.predictor.K if self.predictor else 1, 4))
        self._step = self.step_function = None
        if model.dx == 0 and model.dy == 0:
            fn = build_baseline_step(model, self.predictor, self.history.shape[0], *gains,
                                     **(law or {}))
            self.step_function = fn                 # kept for C export (quadsyn.export)
            self._x, self._u = np.zeros(8), np.zeros(4)
            self._ref = [np.zeros((4, 4)) for _ in range(3)]
            ins, outs = self._law_buffers()
            self._step = bind(fn, [self._x, self.history, *self._ref, *ins], [self._u, *outs])
        self.reset()

    def _law_buffers(self) -> tuple[list, list]:
        """Extra (inputs, outputs) of the compiled step beyond x, hist, P, dP, ddP -> u."""
        return [], []

    def _stepped(self) -> None:
        """After a compiled step: keep what the next step reads (the law's own state)."""

    def reset(self) -> None:
        self.history[:] = 0.0             # row 0: the last command sent (in place: bound)
        self.diagnostics = {}

    def __call__(self, t, x, ref):
        self.diagnostics = closed_form_diagnostics()
        if self._step is None:
            return self._sent(self._numpy_law(t, x, ref))
        for buf, v in zip(self._ref, ref.eval(t + self.tau)):   # row j: t + tau_j
            buf[:] = v
        self._x[:] = x
        if self._step():
            raise RuntimeError(f"{self.name}: the step function failed")
        self._stepped()
        return self._sent(self._u.copy())

    def _targets(self, t: float, x: np.ndarray, ref):
        """The states the law sees and the reference at the same times, each (n, .)."""
        if not self.predict:
            p, dp, ddp = ref.eval(np.array([t]))
            return x[None, :], p, dp, ddp
        X = self.predictor.predict(x, self.history)
        p, dp, ddp = ref.eval(t + self.model.delay_s)
        return X, p, dp, ddp

    def _sent(self, u: np.ndarray) -> np.ndarray:
        if self.history.shape[0] > 1:
            self.history[1:] = self.history[:-1]
        self.history[0] = u
        return u

    def _pick(self, U: np.ndarray) -> np.ndarray:
        # row i was evaluated at axis i's arrival time: keep axis i from it
        return U[_DIAG, _DIAG].copy() if U.shape[0] == 4 else U[0].copy()


class KinematicController(_Baseline):
    """mu_ref = J^-1(psi) [eta_d_dot + K2 tanh(K2^-1 K1 eta_tilde)] (eq. 25)."""

    def __init__(self, name, model, K1, K2, period=DEFAULT_PERIOD, predict=True):
        self.K1, self.K2 = np.asarray(K1, float), np.asarray(K2, float)
        super().__init__(name, model, period, predict, (self.K1, self.K2))

    def _numpy_law(self, t, x, ref):
        X, p, dp, _ = self._targets(t, x, ref)
        return self._pick(kinematic_law(X[:, :4], p, dp, self.K1, self.K2, *self._offsets))


class DynamicCompensationController(_Baseline):
    """mu_ref = M sigma + C mu, sigma = mu_c_dot + K4 tanh(K4^-1 K3 (mu_c - mu)) (eq. 29-30).

    mu_c is the kinematic law of eq. 25 and mu_c_dot its exact derivative: the chain rule through
    J^-1(psi) (psi_dot = omega) and tanh, with eta_tilde_dot = eta_d_dot - J mu from the measured
    (or predicted) velocity and eta_d_ddot from the reference — no finite difference.

    Three options reproduce laws flown in practice (the M100 flight code, see
    :mod:`quadsyn.identify.law_recovery`): ``damping="commanded"`` damps the commanded velocity
    (C mu_c instead of C mu); ``law_model=(M, C)`` gives the diagonals the law uses instead of the
    identified model's (the identified model still predicts over the delays);
    ``command_derivative="backward_difference"`` takes mu_c_dot = (mu_c_k - mu_c_{k-1}) / period,
    0 at the first step after :meth:`reset`. The defaults are eq. 29-30 as printed.
    """

    def __init__(self, name, model, K1, K2, K3, K4, period=DEFAULT_PERIOD, predict=True,
                 damping: str = "measured", law_model=None, command_derivative: str = "exact"):
        self.K1, self.K2 = np.asarray(K1, float), np.asarray(K2, float)
        self.K3, self.K4 = np.asarray(K3, float), np.asarray(K4, float)
        self.damping, self.command_derivative = damping, command_derivative
        self.law_model = None if law_model is None else tuple(
            np.asarray(v, float) for v in law_model)
        if self.law_model is not None:
            self._M, self._C = self.law_model
        elif model.dx == 0 and model.dy == 0:
            self._M, self._C = model.M_diagonal, model.C_diagonal
        else:
            self._M = np.vectorize(model.M, signature="()->(n,n)")
            self._C = np.vectorize(model.C, signature="()->(n,n)")
        self._backward = command_derivative == "backward_difference"
        self._mu_c_prev, self._mu_c_now = np.zeros(4), np.zeros(4)    # compiled step's state
        self._started = np.zeros(1)
        self._mu_c_rows: np.ndarray | None = None                     # numpy law's state
        law = {"damping": damping, "command_derivative": command_derivative,
               "period": float(period)}
        if self.law_model is not None:
            law.update(M=self.law_model[0], C=self.law_model[1])
        super().__init__(name, model, period, predict, (self.K1, self.K2, self.K3, self.K4),
                         law)

    def _law_buffers(self):
        if not self._backward:
            return [], []
        return [self._mu_c_prev, self._started], [self._mu_c_now]

    def _stepped(self):
        if self._backward:
            self._mu_c_prev[:] = self._mu_c_now          # in place: bound to the step
            self._started[0] = 1.0

    def reset(self) -> None:
        super().reset()
        self._mu_c_prev[:] = 0.0
        self._started[0] = 0.0                           # the first step's derivative is 0
        self._mu_c_rows = None

    def _numpy_law(self, t, x, ref):
        X, p, dp, ddp = self._targets(t, x, ref)
        mu = X[:, 4:]
        mu_c, dmu_c = kinematic_law_rate(X[:, :4], mu, p, dp, ddp, self.K1, self.K2,
                                         *self._offsets)
        if self._backward:
            started = self._mu_c_rows is not None
            prev = self._mu_c_rows if started else np.zeros_like(mu_c)
            dmu_c = backward_difference(mu_c, prev, self.period, float(started))
            self._mu_c_rows = mu_c
        U = dynamic_compensation_law(mu, mu_c, dmu_c, self.K3, self.K4, self._M, self._C,
                                     damping=self.damping)
        return self._pick(U)


# -- specs and synthesis ----------------------------------------------------------------------
@described('vector of 4', 'each > 0')
def _gain(value, key):
    g = check_vector(value, key, 4)
    if np.any(g <= 0):
        raise RecipeError(f"{key} should be positive definite (a positive diagonal) "
                          f"but is {g.tolist()}: the Lyapunov argument of the paper needs it")
    return g




@dataclass(frozen=True)
class KinematicSpec(TypedSpec):
    """``type: kinematic``: the gains of eq. 25, the control period and delay handling."""

    name: str = required(identifier(), doc="the controller's name (artifact file name)")
    K1: np.ndarray = required(_gain, doc="gain on the pose error, per axis (x, y, z, psi)")
    K2: np.ndarray = required(_gain, doc="saturation scale of the tanh on the pose error, per axis")
    period_s: float = option(PERIOD, DEFAULT_PERIOD, doc="control period", unit="s")
    delay_compensation: str = option(choice("predict", "none"), "predict",
                                     doc="predict the state over the identified input delay "
                                         "(predict) or not (none)")


@dataclass(frozen=True)
class LawModelSpec(Spec):
    """``model: {M: [4], C: [4]}``: the diagonal model a flight computer's law uses (eq. 29-30)
    instead of the identified model's diagonals (p1, p3, p5, p8 and p9, p11, p13, p18)."""

    M: np.ndarray = required(vector(4, positive=True),
                             doc="inertia diagonal the law uses (p1, p3, p5, p8)")
    C: np.ndarray = required(vector(4, positive=True),
                             doc="damping diagonal the law uses (p9, p11, p13, p18)")

    def to_dict(self) -> dict:
        return {"M": self.M.tolist(), "C": self.C.tolist()}


DAMPING = ("measured", "commanded")
COMMAND_DERIVATIVES = ("exact", "backward_difference")


@dataclass(frozen=True)
class DynamicSpec(TypedSpec):
    """``type: dynamic_compensation``: eq. 29-30 around a kinematic controller listed before.

    ``damping``: the C term damps the measured velocity (``measured``, eq. 29-30 as printed) or
    the commanded one (``commanded``: C mu_c). ``model``: ``{M, C}`` diagonals the law uses
    instead of the identified model's (delay prediction keeps the identified model).
    ``command_derivative``: mu_c_dot ``exact`` (chain rule) or ``backward_difference``
    ((mu_c_k - mu_c_{k-1}) / period_s, 0 at the first step). An artifact without these keys
    has the defaults.
    """

    name: str = required(identifier(), doc="the controller's name (artifact file name)")
    kinematic: str = required(identifier(),
                              doc="the kinematic controller (listed before) whose command is "
                                  "tracked")
    K3: np.ndarray = required(_gain,
                              doc="gain on the velocity error, per axis (u_l, u_m, u_n, omega)")
    K4: np.ndarray = required(_gain,
                              doc="saturation scale of the tanh on the velocity error, per axis")
    period_s: float = option(PERIOD, DEFAULT_PERIOD, doc="control period", unit="s")
    delay_compensation: str = option(choice("predict", "none"), "predict",
                                     doc="predict the state over the identified input delay "
                                         "(predict) or not (none)")
    damping: str = option(choice(*DAMPING), "measured",
                          doc="the C term damps the measured or the commanded velocity")
    model: LawModelSpec | None = option(optional(nested(LawModelSpec)), None,
                                        doc="{M, C} diagonals the law uses instead of the "
                                            "identified model's")
    command_derivative: str = option(choice(*COMMAND_DERIVATIVES), "exact",
                                     doc="mu_c_dot exact (chain rule) or by a backward difference")

    def check(self, key, ctx: LoadContext):
        if ctx is not None and ctx.earlier.get(self.kinematic) != "kinematic":
            raise RecipeError(f"{key}.kinematic: '{self.kinematic}' is not a kinematic "
                              "controller listed before it in synthesize.controllers")


def _model(context: SynthesisContext):
    if context.model is None:
        raise RecipeError(f"{context.key}: a velocity-level controller needs a model: pass "
                          "--model, set the recipe's model key, or run identify first")
    return context.model


def _certificate(gains: Mapping[str, np.ndarray], statement: str) -> dict:
    return certificate({f"{k}_positive_definite": check(np.min(v)) for k, v in gains.items()},
                       statement)


def synthesize_kinematic(spec: KinematicSpec, context: SynthesisContext) -> dict:
    model = _model(context)
    return {"name": spec.name, "type": "kinematic", "level": "velocity",
            "period_s": spec.period_s, "delay_compensation": spec.delay_compensation,
            "K1": spec.K1.tolist(), "K2": spec.K2.tolist(), "model": model.to_dict(),
            "certificate": _certificate({"K1": spec.K1, "K2": spec.K2},
                "With perfect velocity tracking (mu = mu_c) and no delay, V = 1/2 e'e decreases: "
                "V_dot = -e' K2 tanh(K2^-1 K1 e) < 0 for e != 0 when K1, K2 are positive diagonal "
                "(eq. 26-27); tanh bounds the command by |eta_d_dot| + K2.")}


def law_options(damping: str, law_model: dict | None, command_derivative: str) -> dict:
    """The artifact keys of the dynamic compensation's law options (law_model: {M, C} or None)."""
    return {"damping": damping, "law_model": law_model, "command_derivative": command_derivative}


def law_statement(damping: str, law_model, command_derivative: str = "exact") -> str:
    """What eq. 31-33 guarantee for the law as configured."""
    extra = (" - mu_tilde' M^-1 C mu_tilde" if damping == "commanded" else "")
    why = ("; damping the commanded velocity (C mu_c) adds the C/M term"
           if damping == "commanded" else "")
    text = ("With the identified model exact and no delay, V = 1/2 mu_tilde' mu_tilde "
            f"decreases: V_dot = -mu_tilde' K4 tanh(K4^-1 K3 mu_tilde){extra} < 0 (eq. 31-33"
            f"{why}), so mu -> mu_c and the kinematic loop's argument applies (cascade).")
    if command_derivative == "backward_difference":
        text += (" mu_c_dot is the backward difference over one period (an O(T) error in "
                 "sigma that the argument neglects).")
    if law_model is not None:
        text += (" The law uses its own model {M, C}, not the identified one: the argument "
                 "holds only as far as they agree (see the law_model_* checks).")
    return text


def law_model_checks(law_model, model: VelocityModel) -> dict:
    """Informative checks: the law's own diagonals against the identified model's (ratios)."""
    if law_model is None:
        return {}
    out = {}
    for k, ident in (("M", model.M_diagonal), ("C", model.C_diagonal)):
        ratio = np.asarray(law_model[k], float) / ident
        out[f"law_model_{k}_positive"] = check(np.min(law_model[k]))
        # margin >= 0 when every ratio lies within [1/2, 2]
        out[f"law_model_{k}_over_identified"] = check(
            np.log(2.0) - np.max(np.abs(np.log(ratio))), gating=False, ratio=ratio.tolist(),
            requirement="within a factor 2 of the identified diagonal (margin: log 2 - "
                        "max |log ratio|)")
    return out


def synthesize_dynamic(spec: DynamicSpec, context: SynthesisContext) -> dict:
    m = _model(context)
    kin = context.artifacts.get(spec.kinematic)
    if kin is None or kin.get("type") != "kinematic":
        raise RecipeError(f"{context.key}.kinematic: '{spec.kinematic}' is not a kinematic "
                          "controller listed before it in synthesize.controllers")
    Mbar = m.M_diagonal
    law_model = None if spec.model is None else spec.model.to_dict()
    cert = certificate(
        {**{f"{k}_positive_definite": check(np.min(v)) for k, v in {
            "K1": np.asarray(kin["K1"]), "K2": np.asarray(kin["K2"]), "K3": spec.K3,
            "K4": spec.K4, "M_bar_diagonal": Mbar}.items()},
         **law_model_checks(law_model, m)},
        law_statement(spec.damping, law_model, spec.command_derivative))
    return {"name": spec.name, "type": "dynamic_compensation", "level": "velocity",
            "period_s": spec.period_s, "delay_compensation": spec.delay_compensation,
            "kinematic": spec.kinematic, "K1": kin["K1"], "K2": kin["K2"],
            "K3": spec.K3.tolist(), "K4": spec.K4.tolist(),
            **law_options(spec.damping, law_model, spec.command_derivative),
            "M_diagonal": Mbar.tolist(), "model": m.to_dict(), "certificate": cert}


def _model_of(artifact):
    return VelocityModel.from_dict(artifact["model"], f"controller {artifact['name']}")


def build_kinematic(artifact):
    return KinematicController(artifact["name"], _model_of(artifact), artifact["K1"],
                               artifact["K2"], artifact["period_s"],
                               artifact["delay_compensation"] == "predict")


def artifact_law_options(artifact) -> dict:
    """The law options of a dynamic-compensation artifact, checked (absent keys: defaults)."""
    from ..checks import check_choice
    where = f"controller {artifact.get('name')}"
    lm = artifact.get("law_model")
    if lm is not None:
        lm = LawModelSpec.parse(lm, f"{where}.law_model")
        lm = (lm.M, lm.C)
    return {"damping": check_choice(artifact.get("damping", "measured"), f"{where}.damping",
                                    DAMPING),
            "law_model": lm,
            "command_derivative": check_choice(artifact.get("command_derivative", "exact"),
                                               f"{where}.command_derivative",
                                               COMMAND_DERIVATIVES)}


def build_dynamic(artifact):
    return DynamicCompensationController(artifact["name"], _model_of(artifact), artifact["K1"],
                                         artifact["K2"], artifact["K3"], artifact["K4"],
                                         artifact["period_s"],
                                         artifact["delay_compensation"] == "predict",
                                         **artifact_law_options(artifact))


# -- artifacts ------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class KinematicArtifact(ArtifactSpec):
    """``kinematic``'s YAML: the gains of eq. 25 and the model its delay prediction uses."""

    period_s: float = required(period_check, doc="control period [s]")
    delay_compensation: str = required(choice("predict", "none"),
                                       doc="predict the state over the input delays, or not")
    K1: list = required(gains(), doc="eq. 25 gain K1 (positive diagonal)")
    K2: list = required(gains(), doc="eq. 25 saturation K2 (positive diagonal) [m/s]")
    model: dict = required(velocity_model, doc="the identified velocity model (model.yaml)")


@dataclass(frozen=True, kw_only=True)
class DynamicArtifact(KinematicArtifact):
    """``dynamic_compensation``'s YAML: eq. 29-30 around the kinematic gains, with the law's
    options (absent in files written before them: the defaults)."""

    kinematic: str = required(identifier(), doc="the kinematic controller it wraps")
    K3: list = required(gains(), doc="eq. 29 gain K3 (positive diagonal)")
    K4: list = required(gains(), doc="eq. 29 saturation K4 (positive diagonal)")
    damping: str = option(choice(*DAMPING), "measured", doc="C mu (measured) or C mu_c")
    law_model: dict | None = option(optional(kept(nested(LawModelSpec))), None,
                                    doc="the law's own diagonals {M, C}, or null")
    command_derivative: str = option(choice(*COMMAND_DERIVATIVES), "exact",
                                     doc="mu_c_dot: exact (chain rule) or backward_difference")
    M_diagonal: list = required(kept(vector(4, positive=True)),
                                doc="the model's inertia diagonal used (p1, p3, p5, p8)")

    def check(self, key, ctx):
        m = VelocityModel.from_dict(self.model, f"{key.removesuffix(':')}: model")
        if not np.allclose(self.M_diagonal, m.M_diagonal, rtol=1e-9, atol=0.0):
            raise RecipeError(f"{key} M_diagonal is {short(self.M_diagonal)} but the embedded "
                              f"model's p1, p3, p5, p8 are {short(m.M_diagonal.tolist())}")
        return None


def recertify(artifact: dict) -> dict:
    """The margins of a baseline certificate computed again from the artifact's own values:
    each gain's ``<K>_positive_definite`` (its smallest entry), ``M_bar_diagonal_positive_
    definite`` from ``M_diagonal``, and the ``law_model_*`` checks against the embedded model
    (kinematic, dynamic_compensation and flown_law artifacts)."""
    out = {f"{k}_positive_definite": float(np.min(artifact[k]))
           for k in ("K1", "K2", "K3", "K4") if artifact.get(k) is not None}
    if artifact.get("M_diagonal") is not None:
        out["M_bar_diagonal_positive_definite"] = float(np.min(artifact["M_diagonal"]))
    if artifact.get("law_model") is not None:
        checks = law_model_checks(artifact["law_model"], _model_of(artifact))
        out.update({n: c["margin"] for n, c in checks.items()})
    return out


def period_s(artifact: dict) -> float:
    """The control period of an artifact that states ``period_s``."""
    return float(artifact["period_s"])


def _export(artifact, controller, folder):
    from ..export.baseline import export_baseline
    return export_baseline(artifact, controller, folder)


register(Family("kinematic", "velocity", KinematicSpec, synthesize_kinematic, build_kinematic,
                artifact=KinematicArtifact, period=period_s, export=_export, needs_model=True,
                recertify=recertify))
register(Family("dynamic_compensation", "velocity", DynamicSpec, synthesize_dynamic,
                build_dynamic, artifact=DynamicArtifact, period=period_s, export=_export,
                needs_model=True, recertify=recertify))
