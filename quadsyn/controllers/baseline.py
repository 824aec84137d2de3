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
from typing import ClassVar

import numpy as np

from ..certificates import certificate, check
from ..checks import check_vector
from ..errors import RecipeError
from ..models.velocity import VelocityModel
from ..spec import Spec, choice, identifier, number, option, required
from .base import Family, LoadContext, SynthesisContext, closed_form_diagnostics, register
from .delay import DelayPredictor
from .laws import dynamic_compensation_law, kinematic_law, kinematic_law_rate
from .solver_cache import bind
from .step_functions import build_baseline_step

DEFAULT_PERIOD = 1.0 / 30.0   # the M100 SDK loop of the paper's flights
PERIOD = number(positive=True, minimum=1e-3, maximum=10.0,   # a control period
                why="s; a loop runs at 0.1 Hz to 1 kHz")
_DIAG = np.arange(4)


class _Baseline:
    """Shared plumbing: sampling period, command history, delay prediction, the step function."""

    level = "velocity"

    def __init__(self, name: str, model: VelocityModel, period: float, predict: bool,
                 gains: tuple):
        self.name, self.model, self.period = name, model, float(period)
        self.predict = predict and bool(np.any(model.delay_s > 0))
        self.predictor = DelayPredictor(model, self.period) if self.predict else None
        self._offsets = (model.dx, model.dy)
        self._tau = model.delay_s.copy() if self.predict else np.zeros(4)
        self.diagnostics: dict = {}
        self.history = np.zeros((self.predictor.K if self.predictor else 1, 4))
        self._step = self.step_function = None
        if model.dx == 0 and model.dy == 0:
            fn = build_baseline_step(model, self.predictor, self.history.shape[0], *gains)
            self.step_function = fn                 # kept for C export (quadsyn.export)
            self._x, self._u = np.zeros(8), np.zeros(4)
            self._ref = [np.zeros((4, 4)) for _ in range(3)]
            self._step = bind(fn, [self._x, self.history, *self._ref], [self._u])
        self.reset()

    def reset(self) -> None:
        self.history[:] = 0.0             # row 0: the last command sent (in place: bound)
        self.diagnostics = {}

    def __call__(self, t, x, ref):
        self.diagnostics = closed_form_diagnostics()
        if self._step is None:
            return self._sent(self._numpy_law(t, x, ref))
        for buf, v in zip(self._ref, ref.eval(t + self._tau)):   # row j: t + tau_j
            buf[:] = v
        self._x[:] = x
        if self._step():
            raise RuntimeError(f"{self.name}: the step function failed")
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
    """

    def __init__(self, name, model, K1, K2, K3, K4, period=DEFAULT_PERIOD, predict=True):
        self.K1, self.K2 = np.asarray(K1, float), np.asarray(K2, float)
        self.K3, self.K4 = np.asarray(K3, float), np.asarray(K4, float)
        if model.dx == 0 and model.dy == 0:
            self._M, self._C = model.M_diagonal, model.C_diagonal
        else:
            self._M = np.vectorize(model.M, signature="()->(n,n)")
            self._C = np.vectorize(model.C, signature="()->(n,n)")
        super().__init__(name, model, period, predict, (self.K1, self.K2, self.K3, self.K4))

    def _numpy_law(self, t, x, ref):
        X, p, dp, ddp = self._targets(t, x, ref)
        mu = X[:, 4:]
        mu_c, dmu_c = kinematic_law_rate(X[:, :4], mu, p, dp, ddp, self.K1, self.K2,
                                         *self._offsets)
        U = dynamic_compensation_law(mu, mu_c, dmu_c, self.K3, self.K4, self._M, self._C)
        return self._pick(U)


# -- specs and synthesis ----------------------------------------------------------------------
def _gain(value, key):
    g = check_vector(value, key, 4)
    if np.any(g <= 0):
        raise RecipeError(f"{key} should be positive definite (a positive diagonal) "
                          f"but is {g.tolist()}: the Lyapunov argument of the paper needs it")
    return g




@dataclass(frozen=True)
class KinematicSpec(Spec):
    """``type: kinematic``: the gains of eq. 25, the control period and delay handling."""

    extra_keys: ClassVar = ("type",)
    name: str = required(identifier())
    K1: np.ndarray = required(_gain)
    K2: np.ndarray = required(_gain)
    period_s: float = option(PERIOD, DEFAULT_PERIOD)
    delay_compensation: str = option(choice("predict", "none"), "predict")


@dataclass(frozen=True)
class DynamicSpec(Spec):
    """``type: dynamic_compensation``: eq. 29-30 around a kinematic controller listed before."""

    extra_keys: ClassVar = ("type",)
    name: str = required(identifier())
    kinematic: str = required(identifier())
    K3: np.ndarray = required(_gain)
    K4: np.ndarray = required(_gain)
    period_s: float = option(PERIOD, DEFAULT_PERIOD)
    delay_compensation: str = option(choice("predict", "none"), "predict")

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


def synthesize_dynamic(spec: DynamicSpec, context: SynthesisContext) -> dict:
    m = _model(context)
    kin = context.artifacts.get(spec.kinematic)
    if kin is None or kin.get("type") != "kinematic":
        raise RecipeError(f"{context.key}.kinematic: '{spec.kinematic}' is not a kinematic "
                          "controller listed before it in synthesize.controllers")
    Mbar = m.M_diagonal
    return {"name": spec.name, "type": "dynamic_compensation", "level": "velocity",
            "period_s": spec.period_s, "delay_compensation": spec.delay_compensation,
            "kinematic": spec.kinematic, "K1": kin["K1"], "K2": kin["K2"],
            "K3": spec.K3.tolist(), "K4": spec.K4.tolist(),
            "M_diagonal": Mbar.tolist(), "model": m.to_dict(),
            "certificate": _certificate(
                {"K1": np.asarray(kin["K1"]), "K2": np.asarray(kin["K2"]), "K3": spec.K3,
                 "K4": spec.K4, "M_bar_diagonal": Mbar},
                "With the identified model exact and no delay, V = 1/2 mu_tilde' mu_tilde "
                "decreases: V_dot = -mu_tilde' K4 tanh(K4^-1 K3 mu_tilde) < 0 (eq. 31-33), so "
                "mu -> mu_c and the kinematic loop's argument applies (cascade).")}


def _model_of(artifact):
    return VelocityModel.from_dict(artifact["model"], f"controller {artifact['name']}")


def build_kinematic(artifact):
    return KinematicController(artifact["name"], _model_of(artifact), artifact["K1"],
                               artifact["K2"], artifact["period_s"],
                               artifact["delay_compensation"] == "predict")


def build_dynamic(artifact):
    return DynamicCompensationController(artifact["name"], _model_of(artifact), artifact["K1"],
                                         artifact["K2"], artifact["K3"], artifact["K4"],
                                         artifact["period_s"],
                                         artifact["delay_compensation"] == "predict")


register(Family("kinematic", "velocity", KinematicSpec, synthesize_kinematic, build_kinematic,
                needs_model=True))
register(Family("dynamic_compensation", "velocity", DynamicSpec, synthesize_dynamic,
                build_dynamic, needs_model=True))
