"""A new controller family is one module and one register line: this file is that module.

It defines a saturated proportional velocity controller (its spec, synthesis with a
certificate, controller, stated constraints), registers it, and flies it through the
synthesize and validate stages in-process (a subprocess would not see the registration). The
constraint it states, a bound on the plant's x, is exceeded a hand-computed number of control
steps, which metrics.json must count; its certificate must show in report.html.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
import yaml
from scipy.optimize import brentq

from quadsyn.certificates import certificate, check
from quadsyn.controllers.artifact import ArtifactSpec
from quadsyn.controllers.base import (
    REGISTRY,
    Constraints,
    Family,
    SynthesisContext,
    closed_form_diagnostics,
    register,
)
from quadsyn.errors import RecipeError
from quadsyn.models.velocity import DIAGONAL_PAIRS, PARAM_NAMES
from quadsyn.recipe import load_recipe
from quadsyn.spec import Spec, TypedSpec, identifier, number, option, required
from quadsyn.stages.synthesize import run_synthesize
from quadsyn.stages.validate import run_validate

TYPE = "saturated_p"


# -- the family ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class SaturatedPSpec(TypedSpec):
    """``type: saturated_p``: mu_ref = sat(kp J^-1(psi) (eta_ref - eta)) within +-saturation."""

    name: str = required(identifier())
    kp: float = required(number(positive=True))
    saturation: float = required(number(positive=True))
    x_limit: float = required(number())           # the bound on x the family states
    period_s: float = option(number(positive=True), 0.1)


@dataclass(frozen=True, kw_only=True)
class SaturatedPArtifact(ArtifactSpec):
    """Its YAML: the spec's keys as synthesized."""

    kp: float = required(number(positive=True))
    saturation: float = required(number(positive=True))
    x_limit: float = required(number())
    period_s: float = required(number(positive=True))


def period(artifact: dict) -> float:
    return float(artifact["period_s"])


class SaturatedP:
    level = "velocity"

    def __init__(self, name: str, kp: float, saturation: float, period: float):
        self.name, self.kp, self.sat, self.period = name, kp, saturation, period
        self.diagnostics: dict = {}

    def reset(self) -> None:
        self.diagnostics = {}

    def __call__(self, t, x, ref):
        p, _, _ = ref.eval(t)
        e = p - x[:4]
        c, s = math.cos(x[3]), math.sin(x[3])
        body = np.array([c * e[0] + s * e[1], -s * e[0] + c * e[1], e[2], e[3]])   # J^-1 e
        raw = self.kp * body
        u = np.clip(raw, -self.sat, self.sat)
        self.diagnostics = {**closed_form_diagnostics(), "saturated": bool(np.any(u != raw))}
        return u


def synthesize(spec: SaturatedPSpec, ctx: SynthesisContext) -> dict:
    if ctx.model is None:
        raise RecipeError(f"{ctx.key}: needs a velocity model")
    m, c = ctx.model.params[0], ctx.model.params[8]     # p1, p9: the u_l axis
    checks = {
        "kp_positive": check(spec.kp),
        # m x'' + c x' + kp x = kp x_ref: no oscillation when c^2 >= 4 m kp
        "overdamped": check(c * c - 4 * m * spec.kp),
        "period_below_time_constant": check(m / c - spec.period_s, gating=False),
    }
    return {"name": spec.name, "type": TYPE, "level": "velocity", "kp": spec.kp,
            "saturation": spec.saturation, "period_s": spec.period_s,
            "x_limit": spec.x_limit,                    # a key metrics knows nothing about
            "certificate": certificate(checks, "x converges to x_ref without overshoot.")}


def build(artifact: dict) -> SaturatedP:
    return SaturatedP(artifact["name"], artifact["kp"], artifact["saturation"],
                      artifact["period_s"])


def constraints(artifact: dict) -> Constraints:
    s = np.full(4, artifact["saturation"])
    return Constraints(-s, s, None, {"x": (-math.inf, artifact["x_limit"])})


@pytest.fixture
def family():
    register(Family(TYPE, "velocity", SaturatedPSpec, synthesize, build,
                    artifact=SaturatedPArtifact, period=period, constraints=constraints,
                    needs_model=True))
    yield REGISTRY[TYPE]
    REGISTRY.pop(TYPE)


# -- the pipeline -------------------------------------------------------------------------------
M, C, KP, SAT, X_LIMIT, X_REF, T, DURATION = 0.5, 1.0, 0.2, 0.5, 1.0, 5.0, 0.1, 6.0


def _write(tmp_path):
    params = {k: 0.0 for k in PARAM_NAMES}
    params.update({m: M for m, _ in DIAGONAL_PAIRS})
    params.update({c: C for _, c in DIAGONAL_PAIRS})
    (tmp_path / "model.yaml").write_text(yaml.safe_dump({
        "kind": "velocity", "structure": "diagonal", "params": params,
        "delay_s": {"u_l": 0.0, "u_m": 0.0, "u_n": 0.0, "omega": 0.0},
        "point_of_interest": {"dx": 0.0, "dy": 0.0}}))
    (tmp_path / "recipe.yaml").write_text(yaml.safe_dump({
        "name": "new-family", "model": "model.yaml",
        "synthesize": {"controllers": [{"name": "satp", "type": TYPE, "kp": KP,
                                        "saturation": SAT, "x_limit": X_LIMIT,
                                        "period_s": T}]},
        "validate": {"dt": 0.01, "scenarios": [{
            "name": "far-setpoint", "duration_s": DURATION, "plant": "model",
            "reference": {"type": "setpoint", "position": [X_REF, 0.0, 1.0], "yaw": 0.0},
            "initial": {"eta": [0.0, 0.0, 1.0, 0.0]}, "controllers": ["satp"]}]}}))
    return tmp_path / "recipe.yaml"


def expected_violations() -> int:
    """Control steps with x > X_LIMIT, by hand.

    While kp (x_ref - x) >= saturation (x <= 2.5 m) the command is u_l = SAT at every sample,
    so m u' + c u = SAT from rest: u = (SAT/c)(1 - e^(-t/tau)), tau = m/c, and
    x(t) = (SAT/c)(t - tau (1 - e^(-t/tau))). x reaches X_LIMIT = 1 m at t* = 2.4966 s, inside
    that phase; the loop is overdamped (c^2 > 4 m kp), so x then approaches x_ref = 5 m without
    coming back below 1 m. The samples k T beyond t* are k = 25 ... 59 of the 60 in 6 s.
    """
    tau = M / C
    x = lambda t: SAT / C * (t - tau * (1 - math.exp(-t / tau)))   # noqa: E731
    t_star = brentq(lambda t: x(t) - X_LIMIT, 0.0, 10.0)
    assert KP * (X_REF - X_LIMIT) >= SAT and C * C > 4 * M * KP    # the phase argument holds
    k_first = math.floor(t_star / T) + 1
    n_steps = round(DURATION / T)
    return n_steps - k_first


def test_a_family_defined_here_flies_through_synthesize_and_validate(family, tmp_path):
    assert expected_violations() == 35
    recipe = load_recipe(_write(tmp_path))                 # parsed by the family's spec
    assert isinstance(recipe.controller("satp").spec, SaturatedPSpec)
    synth = run_synthesize(recipe, None, tmp_path / "out" / "synthesize")
    art = yaml.safe_load((synth / "satp.yaml").read_text())
    assert art["certificate"]["passed"]
    target = run_validate(recipe, synth, tmp_path / "out" / "validate")
    m = json.loads((target / "metrics.json").read_text())
    run = m["scenarios"]["far-setpoint"]["controllers"]["satp"]
    assert run["constraint_violations"] == expected_violations()
    assert run["solver_failures"] == 0 and not run["diverged"]
    d = run["diagnostics"]
    assert d["control_steps"] == 60 and d["status_closed_form_steps"] == 60
    assert d["fallback_steps"] == 0 and d["iterations_max"] == 0 and d["saturated_steps"] > 25
    html = (target / "report.html").read_text()
    assert "satp (saturated_p): certificate <span class='pass'>passed</span>" in html
    for name in ("kp_positive", "overdamped", "period_below_time_constant"):
        assert f"<td>{name}</td>" in html
    assert "<td>0.6</td>" in html                          # overdamped margin 1 - 4 (0.5)(0.2)
    assert "informative (does not gate)" in html
    assert "x converges to x_ref without overshoot." in html


def test_the_family_is_registered_only_inside_the_test():
    assert TYPE not in REGISTRY


# -- the contract is checked at registration ----------------------------------------------------
def _family(**over):
    given = {"type": "forgetful", "level": "velocity", "spec": SaturatedPSpec,
             "synthesize": synthesize, "build": build, "artifact": SaturatedPArtifact,
             "period": period, **over}
    return Family(**given)


@dataclass(frozen=True)
class UntypedSpec(Spec):
    """A spec that forgot to handle ``type`` (it derives from Spec, not TypedSpec)."""

    extra_keys: ClassVar = ()
    name: str = required(identifier())


@pytest.mark.parametrize("over, match", [
    ({"period": None}, r"'forgetful' cannot be registered: it has no period hook: "
                       r"period=<period\(artifact\) -> the control period \[s\]>"),
    ({"spec": UntypedSpec}, r"'forgetful' cannot be registered: its recipe spec does not "
                            r"handle the entry's 'type' key: derive it from "
                            r"quadsyn.spec.TypedSpec"),
    ({"artifact": None}, r"it declares no artifact spec"),
    ({"artifact": SaturatedPSpec}, r"it declares no artifact spec"),
    ({"build": lambda: None}, r"its build hook should take 1 argument: build\(artifact\)"),
    ({"period": lambda a, b: 0.1}, r"its period hook should take 1 argument"),
    ({"export": lambda a: None}, r"its export hook should take 3 arguments"),
    ({"level": "torque"}, r"level 'torque' is not one of velocity, thrust_attitude, motor"),
])
def test_a_family_missing_a_piece_fails_at_registration(over, match):
    with pytest.raises(TypeError, match=match):
        register(_family(**over))
    assert "forgetful" not in REGISTRY


def test_every_missing_piece_is_named_at_once():
    with pytest.raises(TypeError) as info:
        register(_family(period=None, spec=UntypedSpec))
    assert "no period hook" in str(info.value) and "TypedSpec" in str(info.value)
