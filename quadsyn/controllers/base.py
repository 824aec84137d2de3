"""The controller protocol shared by every family, and the registry of controller types.

A controller is built ready to use from its synthesis artifact (a CasADi solver is generated in
the constructor, not in a later ``setup()``) and is called as ``u = ctrl(t, x, ref)`` at its own
sampling period ``period`` [s]; the simulator holds ``u`` until the next sample. ``ref`` is a
:class:`quadsyn.sim.references.Reference`: ``ref.eval(t)`` returns position/yaw (x, y, z, psi) and
its first and second time derivatives, for scalar or array ``t``, so predictive controllers can
preview the reference over their horizon.

``diagnostics`` is a dict the controller refills at every step with scalars; the simulator
records it and it never feeds back into the controller. Every controller fills the four keys of
:data:`DIAGNOSTICS` (one vocabulary for all families, baselines included) and adds its own
counters (``lyapunov_active``, ``terminal_use``, ...): booleans are summed as ``<key>_steps`` in
``metrics.json``, numbers averaged (``<key>_mean``, ``<key>_max``), and every ``status`` value
counted as ``status_<value>_steps``. ``solver_failures`` counts the steps whose status is in
:data:`FAILED_STATUSES` (:func:`is_failure`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

LEVELS = ("velocity", "thrust_attitude", "motor")

# the keys every controller fills at every step
DIAGNOSTICS = {
    "solve_time_s": "measured wall time of the controller's own solve [s]; 0.0 without a solve",
    "status": "one of STATUSES",
    "fallback": "True when a fallback law was applied instead of the solve's result",
    "iterations": "solver iterations of the step (0 for a closed-form law, -1 where the solver "
                  "does not report them)",
}
STATUSES = {
    "solved": "the solver's result was accepted and applied (for a real-time iteration: its "
              "step met the constraints)",
    "feasible": "the solver stopped before converging (iteration cap) but its plan was checked "
                "to meet every constraint and was applied",
    "over_budget": "the solve succeeded but took longer than its time budget; the fallback "
                   "was applied",
    "relaxed": "the problem as posed was infeasible and was solved with a constraint dropped",
    "failed": "the solver gave no accepted result (what was applied is told by fallback)",
    "closed_form": "a closed-form law: no solve",
    "local": "no solve: the certified local law applies (dual mode inside the terminal set)",
}
# the statuses metrics counts as solver failures (one place; see quadsyn.evaluate.metrics)
FAILED_STATUSES = ("failed", "relaxed")


def is_failure(status: str | None) -> bool:
    """Whether a step's ``status`` counts as a solver failure."""
    return status in FAILED_STATUSES


def closed_form_diagnostics() -> dict:
    """The diagnostics of a closed-form law's step."""
    return {"solve_time_s": 0.0, "status": "closed_form", "fallback": False, "iterations": 0}


class Controller(Protocol):
    name: str
    level: str
    period: float
    diagnostics: dict

    def reset(self) -> None: ...

    def __call__(self, t: float, x: np.ndarray, ref: Any) -> np.ndarray: ...


@dataclass(frozen=True)
class LoadContext:
    """What a controller spec's ``check`` sees of the rest of the recipe at load time."""

    dx: float = 0.0                                  # the vehicle's point-of-interest offsets
    dy: float = 0.0
    earlier: Mapping[str, str] = field(default_factory=dict)   # controllers before: name -> type
    base_dir: Any = None                             # the recipe's folder: relative paths


class UsedArtifacts(Mapping):
    """The earlier artifacts, recording which ones a synthesis reads (``used``): an artifact
    built from another is stale when that one's recipe entry changes."""

    def __init__(self, artifacts: Mapping[str, dict]):
        self._artifacts, self.used = artifacts, set()

    def __getitem__(self, name):
        value = self._artifacts[name]
        self.used.add(name)
        return value

    def __iter__(self):
        self.used.update(self._artifacts)          # iterating reads every one
        return iter(self._artifacts)

    def __len__(self):
        return len(self._artifacts)


@dataclass(frozen=True)
class SynthesisContext:
    """What a family's ``synthesize`` may use besides its own spec."""

    key: str = "controller"           # the entry's recipe path, for error messages
    model: Any = None                 # VelocityModel or None
    artifacts: Mapping[str, dict] = field(default_factory=dict)   # earlier artifacts by name
    folder: Any = None                # where the artifact will be written (paths inside it)


@dataclass(frozen=True)
class Constraints:
    """The bounds a controller's artifact states; metrics count every step that exceeds one.

    ``u_min``/``u_max`` are on the command the controller sends, ``du_max`` on its change per
    control step, ``state_bounds`` maps a plant state name to ``(lower, upper)`` in the state's
    own unit.
    """

    u_min: np.ndarray | None = None
    u_max: np.ndarray | None = None
    du_max: np.ndarray | None = None
    state_bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)


def input_constraints(artifact: dict) -> Constraints:
    """The default: the artifact's ``u_min``/``u_max`` (and ``du_max``) where it states them."""
    get = (lambda k: None if artifact.get(k) is None else np.asarray(artifact[k], float))
    return Constraints(get("u_min"), get("u_max"), get("du_max"))


@dataclass(frozen=True)
class Family:
    """One recipe ``type``: its specs, synthesis, controller, period, export, constraints, figures.

    The contract, checked by :func:`register` when the family's module is imported:

    - ``spec``: a :class:`quadsyn.spec.TypedSpec` subclass (it accepts the entry's ``type``);
      the recipe loader parses the entry with ``spec.parse(entry, key, LoadContext)`` so every
      recipe error surfaces before a stage runs;
    - ``synthesize(spec, SynthesisContext) -> dict``: the YAML-ready artifact, its
      ``certificate`` block included;
    - ``artifact``: a :class:`quadsyn.controllers.artifact.ArtifactSpec` subclass declaring
      every key of that artifact; a file read back is parsed by it (exit 2 naming the file and
      key) before ``build`` sees it;
    - ``build(artifact) -> Controller``: the ready controller;
    - ``period(artifact) -> float``: its control period [s] (what the simulator samples at, what
      the report's windows and the export's harness use);
    - ``export(artifact, controller, folder) -> dict`` or None: writes the C library of the
      controller's step into ``folder`` and returns what ``export.json`` records;
    - ``constraints(artifact) -> Constraints``: what metrics count as violations;
    - ``figures(artifacts, traces) -> [(title, Figure)]``: the family's report figures
      (families that register the same function are drawn by one call with all their
      artifacts; import matplotlib inside it, so that importing the controllers stays cheap);
    - ``recertify(artifact) -> {check name: margin}`` or None: the certificate's margins the
      family can compute again, cheaply, from the artifact's own values (gains positive
      definite, the model's diagonals); every reader compares them with the stored ones, and
      every family's stored ``passed`` is re-derived from its margins
      (:func:`quadsyn.certificates.disagreements`), so an edited certificate is refused.
    """

    type: str
    level: str
    spec: type
    synthesize: Callable[[Any, SynthesisContext], dict]
    build: Callable[[dict], Controller]
    artifact: type | None = None
    period: Callable[[dict], float] | None = None
    export: Callable[[dict, Any, Any], dict] | None = None
    constraints: Callable[[dict], Constraints] = input_constraints
    figures: Callable[[dict, dict], list] | None = None
    needs_model: bool = False
    recertify: Callable[[dict], dict] | None = None


REGISTRY: dict[str, Family] = {}


def synthesize_entry(entry: Mapping, key: str = "controller", *, model: Any = None,
                     artifacts: Mapping[str, dict] | None = None, dx: float = 0.0,
                     dy: float = 0.0, base_dir=None, folder=None) -> dict:
    """One recipe entry parsed by its family's spec and synthesized, as the stages do it.

    ``artifacts`` are the earlier controllers (their types are what the spec's cross-reference
    checks see); ``base_dir`` resolves the entry's relative paths, ``folder`` is where the
    artifact would be written (paths inside it are relative to it). For scripts and tests; the
    recipe loader and the synthesize stage do the same in two steps.
    """
    from ..checks import check_choice
    artifacts = dict(artifacts or {})
    family = REGISTRY[check_choice(entry.get("type"), f"{key}.type", sorted(REGISTRY))]
    earlier = {n: a["type"] for n, a in artifacts.items()}
    spec = family.spec.parse(entry, key, LoadContext(dx, dy, earlier, base_dir))
    return family.synthesize(spec, SynthesisContext(key, model, artifacts, folder))


def _arity(fn) -> int | None:
    import inspect
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return None
    return sum(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is p.empty
               for p in params)


def contract_violations(family: Family) -> list[str]:
    """What ``family`` lacks of the contract written in :class:`Family` (empty: complete)."""
    from ..spec import TypedSpec
    from .artifact import ArtifactSpec
    out = []
    if family.level not in LEVELS:
        out.append(f"level {family.level!r} is not one of {', '.join(LEVELS)}")
    if not (isinstance(family.spec, type) and issubclass(family.spec, TypedSpec)):
        out.append("its recipe spec does not handle the entry's 'type' key: derive it from "
                   "quadsyn.spec.TypedSpec")
    if not (isinstance(family.artifact, type) and issubclass(family.artifact, ArtifactSpec)):
        out.append("it declares no artifact spec: artifact=<a quadsyn.controllers.artifact."
                   "ArtifactSpec subclass listing every key of its YAML>")
    for hook, n, what in (("synthesize", 2, "synthesize(spec, context) -> artifact"),
                          ("build", 1, "build(artifact) -> Controller"),
                          ("period", 1, "period(artifact) -> the control period [s]")):
        fn = getattr(family, hook)
        if fn is None or not callable(fn):
            out.append(f"it has no {hook} hook: {hook}=<{what}>")
        elif _arity(fn) not in (None, n):
            out.append(f"its {hook} hook should take {n} argument{'s' * (n > 1)}: {what}")
    if family.recertify is not None and _arity(family.recertify) not in (None, 1):
        out.append("its recertify hook should take 1 argument: recertify(artifact) -> "
                   "{check: margin}")
    if family.export is not None and _arity(family.export) not in (None, 3):
        out.append("its export hook should take 3 arguments: export(artifact, controller, "
                   "folder) -> dict")
    return out


def register(family: Family) -> Family:
    """Add ``family`` to :data:`REGISTRY` after checking it keeps the contract of
    :class:`Family`: a missing piece is a ``TypeError`` naming it, when the family's module is
    imported (never a failure later, at validate)."""
    missing = contract_violations(family)
    if missing:
        raise TypeError(f"controller family {family.type!r} cannot be registered: "
                        + "; ".join(missing))
    REGISTRY[family.type] = family
    return family
