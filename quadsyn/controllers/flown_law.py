"""``type: flown_law``: the tracking law a logged closed-loop flight flew, recovered and flown.

The recipe names a tracking flight's log (the keys of a ``reference: {type: log}`` block: path,
format, variables | columns, time; the path relative to the recipe's folder). Synthesis runs
:func:`quadsyn.identify.law_recovery.recover_law` on it and refuses (exit code 2) a law it does
not recover: the kinematic stage (eq. 25) and the compensation (eq. 29-30) must each reproduce
the logged commands within the rule of that module (p99 |residual| at most 5 % of the p99
|logged signal| on every axis). The artifact is a dynamic-compensation one (K1 .. K4,
``damping``, ``command_derivative``, ``law_model`` {M, C}: the flight computer's own diagonal
model, ``delay_compensation: none`` as flown, the identified model embedded for the plant and
any prediction) with a ``recovery`` block (gains with standard errors, residuals per axis, the
structure chosen against the others, the rule, the log's path relative to the artifact's folder
and its sha256). It builds a :class:`~quadsyn.controllers.baseline.DynamicCompensationController`
with those options.

If the log shows a pure kinematic law (mu_ref equal to the logged mu_c, or following eq. 25
alone), the artifact says ``law: kinematic`` (K1, K2 only) and builds a
:class:`~quadsyn.controllers.baseline.KinematicController`: the type stays ``flown_law`` so the
recipe's validate section still finds it.

The law is evaluated on the current state; when the log's law matched the state of the previous
sample better (``recovery.state_sample: k-1``), the artifact notes that flying it on the current
state differs from the flight by that one sample.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from ..artifacts import artifact_path, sha256
from ..certificates import certificate, check
from ..errors import RecipeError
from ..sim.references import LogSpec
from ..spec import (
    TypedSpec,
    block,
    choice,
    described,
    identifier,
    internal,
    mapping,
    nested,
    option,
    optional,
    required,
)
from .artifact import gains, kept
from .base import Family, register
from .baseline import (
    COMMAND_DERIVATIVES,
    DAMPING,
    PERIOD,
    DynamicCompensationController,
    KinematicArtifact,
    KinematicController,
    LawModelSpec,
    _export,
    _model,
    _model_of,
    artifact_law_options,
    law_model_checks,
    law_statement,
    period_s,
    recertify,
)

STAGES = ("kinematic", "compensation")


@dataclass(frozen=True)
class FlownLogSpec(LogSpec):
    """The ``log`` block of ``flown_law``: a ``reference: {type: log}`` block without ``type``
    (path, format, variables | columns, time), read and checked when the recipe is loaded."""

    extra_keys: ClassVar = ()


@dataclass(frozen=True)
class FlownLawSpec(TypedSpec):
    """``type: flown_law``: the law recovered from ``log`` (see the module); ``period_s`` is the
    flight code's period (default: the log's median sample period), the step of a backward
    difference and the controller's period; ``delay_compensation`` as the baselines (default
    ``none``, as flown)."""

    name: str = required(identifier(), doc="the controller's name (artifact file name)")
    log: dict = required(described("mapping", spec=FlownLogSpec)(mapping()),
                         doc="the closed-loop flight log the law is recovered from (as reference "
                             "type log, without type)")
    period_s: float | None = option(optional(PERIOD), None,
                                    doc="the flight code's period (null: the log's median sample "
                                        "period)", unit="s")
    delay_compensation: str = option(choice("predict", "none"), "none",
                                     doc="predict the state over the identified input delay "
                                         "(predict) or not (none)")
    source: FlownLogSpec | None = internal()

    def check(self, key, ctx):
        return self.replace(source=FlownLogSpec.parse(self.log, f"{key}.log", ctx))


def _refusal(key: str, result: dict) -> RecipeError:
    """One line: the stage not recovered, its worst axis' residual against the threshold."""
    stage = next(s for s in STAGES if not result[s]["recovered"])
    part = result[stage]
    if part.get("residual") is None:             # no logged mu_c: one fit against mu_ref
        stage, part = "kinematic + compensation (fitted together against mu_ref)", \
            result["compensation"]
    axis = part["worst_axis"]
    a = part["residual"][axis]
    return RecipeError(
        f"{key}.log: the {stage} law is not recovered from {Path(result['source']).name}: on "
        f"axis {axis} the p99 |residual| {a['p99']:.3g} is {100 * a['p99_ratio']:.3g} % of the "
        f"logged p99 {a['p99_logged']:.3g}, above the threshold of "
        f"{100 * result['threshold']:g} %")


def _recovery_block(result: dict, path: Path, folder) -> dict:
    """The artifact's ``recovery``: the result, the log as {path (relative to the artifact's
    folder), sha256}."""
    where = artifact_path(path, folder) if folder is not None else str(path)
    block = {k: v for k, v in result.items() if k != "source"}
    return {"log": {"path": where, "sha256": sha256(path)}, **block}


def recover(spec: FlownLawSpec, key: str, print_lines: bool = False):
    """``(log, result)`` of :func:`~quadsyn.identify.law_recovery.recover_law` on the spec's
    log at its period; with ``print_lines`` the result's summary lines (``quadsyn
    recover-law``). A law not recovered is a RecipeError (see :func:`_refusal`), after the
    lines when they are asked for."""
    from ..identify.law_recovery import recover_law, summary
    log = spec.source.log(f"{key}.log")
    period = spec.period_s if spec.period_s is not None else float(np.median(np.diff(log.t)))
    result = recover_law(log, period)
    if print_lines:
        return _lines_then_refusal(summary(result), key, result)
    if not result["recovered"]:
        raise _refusal(key, result)
    return log, result


def _lines_then_refusal(lines, key, result):
    yield from lines
    if not result["recovered"]:
        raise _refusal(key, result)


def synthesize_flown(spec: FlownLawSpec, context) -> dict:
    model = _model(context)
    log, result = recover(spec, context.key)
    kin, comp = result["kinematic"], result["compensation"]
    art = {"name": spec.name, "type": "flown_law", "level": "velocity", "law": result["law"],
           "period_s": result["period_s"], "delay_compensation": spec.delay_compensation,
           "K1": kin["K1"], "K2": kin["K2"]}
    gains = {"K1": np.asarray(kin["K1"]), "K2": np.asarray(kin["K2"])}
    checks = {f"{s}_recovered": check(result["threshold"] - result[s]["worst_p99_ratio"],
                                      requirement=result["rule"]) for s in STAGES}
    if result["law"] == "dynamic_compensation":
        law_model = {"M": comp["M"], "C": comp["C"]}
        art.update(K3=comp["K3"], K4=comp["K4"], damping=comp["damping"],
                   command_derivative=comp["command_derivative"], law_model=law_model)
        gains.update(K3=np.asarray(comp["K3"]), K4=np.asarray(comp["K4"]))
        checks.update(law_model_checks(law_model, model))
        statement = law_statement(comp["damping"], law_model, comp["command_derivative"])
    else:
        statement = ("With perfect velocity tracking (mu = mu_c) and no delay, V = 1/2 e'e "
                     "decreases: V_dot = -e' K2 tanh(K2^-1 K1 e) < 0 for e != 0 (eq. 26-27).")
    checks = {**{f"{k}_positive_definite": check(np.min(v)) for k, v in gains.items()},
              **checks}
    if kin["state_sample"] != "k":
        checks["state_sample_current"] = check(-1.0, gating=False, note=(
            "the log's law used the state of the previous sample; flown here on the current "
            "state"))
    art["model"] = model.to_dict()
    art["recovery"] = _recovery_block(result, spec.source.resolved or Path(spec.source.path),
                                      context.folder)
    art["certificate"] = certificate(checks, (
        f"The law flown in {log.name}, recovered by the rule: {result['rule']}. " + statement))
    return art


def build_flown(artifact):
    model = _model_of(artifact)
    predict = artifact["delay_compensation"] == "predict"
    if artifact.get("law") == "kinematic":
        return KinematicController(artifact["name"], model, artifact["K1"], artifact["K2"],
                                   artifact["period_s"], predict)
    return DynamicCompensationController(artifact["name"], model, artifact["K1"],
                                         artifact["K2"], artifact["K3"], artifact["K4"],
                                         artifact["period_s"], predict,
                                         **artifact_law_options(artifact))


@dataclass(frozen=True, kw_only=True)
class FlownArtifact(KinematicArtifact):
    """``flown_law``'s YAML: the recovered law (kinematic, or with the compensation's gains,
    options and the flight computer's model) and the recovery it came from."""

    law: str = required(choice("kinematic", "dynamic_compensation"), doc="the law recovered")
    K3: list | None = option(gains(), None, doc="eq. 29 gain K3 (dynamic_compensation)")
    K4: list | None = option(gains(), None, doc="eq. 29 saturation K4 (dynamic_compensation)")
    damping: str = option(choice(*DAMPING), "measured", doc="C mu (measured) or C mu_c")
    law_model: dict | None = option(optional(kept(nested(LawModelSpec))), None,
                                    doc="the flight computer's diagonals {M, C}")
    command_derivative: str = option(choice(*COMMAND_DERIVATIVES), "exact",
                                     doc="mu_c_dot as the flight code computed it")
    recovery: dict = required(block(), doc="the log, residuals and rule of the recovery")

    def check(self, key, ctx):
        if self.law == "dynamic_compensation":
            for k in ("K3", "K4"):
                if getattr(self, k) is None:
                    raise RecipeError(f"{key.removesuffix(':')}: missing required key '{k}' "
                                      "(law is dynamic_compensation)")


register(Family("flown_law", "velocity", FlownLawSpec, synthesize_flown, build_flown,
                artifact=FlownArtifact, period=period_s, export=_export, needs_model=True,
                recertify=recertify))
