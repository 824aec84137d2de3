"""The recipe's ``validate`` section as typed specs: the integration step and the scenarios.

A scenario names its plant (:data:`quadsyn.sim.plants.PLANTS`), its reference
(:data:`quadsyn.sim.references.REFERENCES`), the initial state in the plant's own terms and the
controllers that fly it. Everything a recipe alone decides is checked when it is loaded:
the keys and values of each element, files that must exist (relative paths resolve against the
recipe's folder), controllers that are not in ``synthesize.controllers`` and controllers that
command another level than the plant takes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .checks import short, unknown_key
from .errors import RecipeError
from .sim.plants import parse_plant, plant_initial, plant_level
from .sim.references import parse_reference
from .spec import (
    Spec,
    choice,
    described,
    identifier,
    integer,
    internal,
    mapping,
    names,
    nested,
    number,
    option,
    optional,
    required,
)

# what the validation report may rank controllers by: METRIC or METRIC.AXIS (lower is better)
RANK_METRICS = ("steady_rmse", "steady_max_abs_error", "rmse", "max_abs_error",
                "transient_rmse", "transient_max_abs_error")
RANK_SCALARS = ("settling_time_s",)
RANK_AXES = ("x", "y", "z", "psi", "position")
DEFAULT_RANK = "steady_rmse.position"


def rank_metric():
    """``METRIC[.AXIS]`` with METRIC one of :data:`RANK_METRICS` (AXIS of :data:`RANK_AXES`,
    default ``position``) or ``settling_time_s``; normalised to ``METRIC.AXIS``."""
    def check(v, k):
        if not isinstance(v, str) or not v:
            raise RecipeError(f"{k} should be a metric name such as {DEFAULT_RANK} but is "
                              f"{short(v)}")
        metric, _, axis = v.partition(".")
        if metric in RANK_SCALARS and not axis:
            return metric
        if metric not in RANK_METRICS:
            raise unknown_key(k, metric, RANK_METRICS + RANK_SCALARS)
        axis = axis or "position"
        if axis not in RANK_AXES:
            raise RecipeError(f"{k} = {v}: the axis should be one of {', '.join(RANK_AXES)} "
                              f"but is {axis!r}")
        return f"{metric}.{axis}"
    return described("string", "METRIC or METRIC.AXIS (see validate.rank_by)")(check)


@described('mapping', '{source, upper_bounds: {controller: {METRIC.AXIS: number}}}')
def _published(value, key):
    """``{source: TEXT, upper_bounds: {controller: {METRIC.AXIS: number}}}``: values a paper
    publishes for the scenario, shown beside quadsyn's (never used in a computation)."""
    if not isinstance(value, Mapping):
        raise RecipeError(f"{key} should be a mapping with source and upper_bounds but is "
                          f"{short(value)}")
    for k in value:
        if k not in ("source", "upper_bounds"):
            raise unknown_key(key, k, ("source", "upper_bounds"))
    src = value.get("source")
    if not isinstance(src, str) or not src:
        raise RecipeError(f"{key}.source should be a non-empty string (where the values are "
                          f"published) but is {short(src)}")
    bounds = value.get("upper_bounds") or {}
    if not isinstance(bounds, Mapping):
        raise RecipeError(f"{key}.upper_bounds should be a mapping controller -> "
                          f"{{METRIC.AXIS: value}} but is {short(bounds)}")
    check, out = rank_metric(), {}
    for ctrl, vals in bounds.items():
        if not isinstance(vals, Mapping):
            raise RecipeError(f"{key}.upper_bounds.{ctrl} should be a mapping METRIC.AXIS -> "
                              f"number but is {short(vals)}")
        out[str(ctrl)] = {}
        for m, v in vals.items():
            name = check(m, f"{key}.upper_bounds.{ctrl}.{m}")
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise RecipeError(f"{key}.upper_bounds.{ctrl}.{m} should be a number but is "
                                  f"{short(v)}")
            out[str(ctrl)][name] = float(v)
    return {"source": src, "upper_bounds": out}


@dataclass(frozen=True)
class ValidateContext:
    """What a scenario's checks see of the rest of the recipe."""

    base_dir: Path | None = None
    levels: Mapping[str, str] = field(default_factory=dict)   # controller name -> its level
    dt: float = 0.01
    rank_by: str = DEFAULT_RANK


MAX_STEPS = 2_000_000        # integration steps per run: about a minute of simulation
# The amount of work one validate may ask for, bounded when the recipe is loaded (issue 20):
MAX_RUNS = 10_000            # sweep draws per scenario x controller: the p5/p95 the report
#   shows have a sampling error of 0.2 percentile points at 10,000 draws; more add nothing seen
MAX_SCENARIOS = 100          # scenarios in validate.scenarios (each a section of the report)
MAX_SCENARIO_CONTROLLERS = 50   # controllers flown in one scenario (one table, one figure)
MAX_FLIGHTS = 100_000        # flights (scenarios x controllers x max(runs, 1)) in one validate:
#   each a closed-loop simulation of up to MAX_STEPS steps; at a second a flight (a 30 s
#   scenario at dt 0.01) that is a day of one core


@described('mapping or from_log', "the plant's initial-state keys")
def _initial(value, key):
    if value == "from_log":
        return value
    return mapping()(value, key)


@dataclass(frozen=True)
class Scenario(Spec):
    """One ``validate.scenarios`` entry. ``steady_after_s`` defaults to a third of the duration;
    ``plant``, ``reference`` and ``initial`` hold their parsed specs after loading."""

    name: str = required(identifier(), doc="the scenario's name")
    duration_s: float = required(number(positive=True, maximum=3600.0,
                                        why="one simulated hour at most"),
                                 doc="simulated time", unit="s")
    reference: Any = required(mapping(), doc="the reference, by type (see References)")
    initial: Any = required(_initial,
                            doc="the initial state, by name for the plant (see Plants), or "
                                "from_log")
    controllers: tuple = required(names(maximum=MAX_SCENARIO_CONTROLLERS,
                                        why="controllers flown in one scenario"),
                                  doc="the controllers flown, by name")
    plant: Any = option(described("string or mapping", "a plant type or {type, options}")(
                            lambda v, k: v), "model",
                        doc="the plant, a type or {type, options} (see Plants)")
    steady_after_s: float | None = option(number(nonnegative=True), None,
                                          doc="start of the steady-state window (null: a third of "
                                              "the duration)", unit="s")
    implementation: str = option(choice("python", "c"), "python",
                                 doc="what flies: the controllers' Python step, or their exported "
                                     "C step (quadsyn export) compiled and called in the same "
                                     "loop (software in the loop; every controller of the "
                                     "scenario needs a C export)")
    compare: str = option(choice("none", "flown"), "none",
                          doc="also score the logged flight of a reference of type log (flown)")
    rank_by: str | None = option(optional(rank_metric()), None,
                                 doc="what the report ranks controllers by (null: "
                                     "validate.rank_by)")   # default: validate.rank_by
    published: dict | None = option(optional(_published), None,
                                    doc="{source, upper_bounds}: published figures the metrics "
                                        "must not exceed")
    key: str = internal("")

    @property
    def plant_kind(self) -> str:
        return self.plant.kind

    def check(self, key: str, ctx: ValidateContext | None):
        ctx = ctx or ValidateContext()
        dur, dt = self.duration_s, ctx.dt
        if dur < 2 * dt:
            raise RecipeError(f"{key}.duration_s = {dur:g} is shorter than two steps of "
                              f"dt = {dt:g}")
        if dur / dt > MAX_STEPS:
            raise RecipeError(f"{key}: duration_s / dt = {dur / dt:.3g} integration steps is "
                              f"more than the {MAX_STEPS:.0e} quadsyn simulates in one run "
                              "(raise validate.dt or shorten the scenario)")
        steady = dur / 3.0 if self.steady_after_s is None else self.steady_after_s
        if steady >= dur:
            raise RecipeError(f"{key}.steady_after_s = {steady:g} is not before the end "
                              f"of the scenario ({dur:g} s)")
        plant = parse_plant(self.plant, f"{key}.plant", ctx)
        level = plant_level(plant)
        reference = parse_reference(self.reference, f"{key}.reference", ctx)
        logged = getattr(reference, "initial_mapping", None)
        if (self.initial == "from_log" or self.compare == "flown") and logged is None:
            what = "initial: from_log" if self.initial == "from_log" else "compare: flown"
            raise RecipeError(f"{key}: {what} needs a reference of type log (a logged flight)")
        given = logged(level) if self.initial == "from_log" else self.initial
        initial = plant_initial(plant).parse(given, f"{key}.initial", ctx)
        for i, c in enumerate(self.controllers):
            if c not in ctx.levels:
                have = ", ".join(sorted(ctx.levels)) or "none"
                raise RecipeError(f"{key}.controllers[{i}]: '{c}' is not a controller of "
                                  f"synthesize.controllers (have {have})")
            if ctx.levels[c] != level:
                raise RecipeError(f"{key}.controllers[{i}]: controller '{c}' commands the "
                                  f"{ctx.levels[c]} level but plant '{plant.kind}' takes "
                                  f"{level} inputs")
        for c in (self.published or {}).get("upper_bounds", {}):
            if c not in self.controllers:
                raise RecipeError(f"{key}.published.upper_bounds.{c}: is not a controller of "
                                  f"this scenario (have {', '.join(self.controllers)})")
        return self.replace(plant=plant, reference=reference, initial=initial,
                            steady_after_s=steady, key=key,
                            rank_by=self.rank_by or ctx.rank_by)


@dataclass(frozen=True)
class SweepSpec(Spec):
    """``validate.sweep: {runs, seed}``: every scenario x controller flown ``runs`` times, draw i
    seeded from (recipe, scenario, i, seed) (:func:`quadsyn.sim.sweep.draw_seed`)."""

    runs: int = option(integer(minimum=1, maximum=MAX_RUNS,
                               why="draws per scenario x controller"), 20,
                       doc="draws per scenario and controller")
    seed: int = option(integer(minimum=0), 0, doc="seed of the draws")


@described('list of mappings', 'non-empty', spec=Scenario)
def _scenarios(value, key):
    if not isinstance(value, list) or not value:
        raise RecipeError(f"{key} should be a non-empty list of scenarios but is {short(value)}")
    if len(value) > MAX_SCENARIOS:
        raise RecipeError(f"{key} has {len(value):,} scenarios, more than the {MAX_SCENARIOS} "
                          "quadsyn flies in one validate; split the recipe")
    return value


def check_work(validate, runs: int | None = None, key: str = "validate.sweep.runs") -> None:
    """Refuse a validate whose draws (``runs``, default the sweep's) exceed MAX_RUNS or whose
    flights exceed MAX_FLIGHTS, naming ``key``; before any stage runs."""
    if validate is None:
        return
    if runs is None:
        runs = validate.sweep.runs if validate.sweep is not None else None
    if runs is not None and runs > MAX_RUNS:
        raise RecipeError(f"{key} should be at most {MAX_RUNS:,} (draws per scenario x "
                          f"controller) but is {runs:,}")
    pairs = sum(len(s.controllers) for s in validate.scenarios)
    flights = pairs * max(runs or 1, 1)
    if flights > MAX_FLIGHTS:
        raise RecipeError(f"{key}: {pairs:,} scenario x controller pairs x {runs or 1:,} "
                          f"draws is {flights:,} flights, more than the {MAX_FLIGHTS:,} one "
                          "validate flies; fewer draws or fewer controllers")


@dataclass(frozen=True, kw_only=True)
class ValidateConfig(Spec):
    """The ``validate`` section: ``dt`` [s] (the integration step), the scenarios and
    ``rank_by``, what the report ranks each scenario's controllers by (a scenario may set its
    own)."""

    dt: float = option(number(positive=True, minimum=1e-5, maximum=0.1,
                              why="s; the integration step of a flight-control simulation"), 0.01,
                       doc="integration step (controllers sample at their own period)", unit="s")
    scenarios: tuple = required(_scenarios, doc="the scenarios flown")
    sweep: SweepSpec | None = option(nested(SweepSpec), None,
                                     doc="fly every scenario runs times with fresh random draws")
    rank_by: str = option(rank_metric(), DEFAULT_RANK,
                          doc="what the report ranks controllers by: METRIC or METRIC.AXIS")

    def check(self, key: str, ctx: ValidateContext | None):
        ctx = ValidateContext(getattr(ctx, "base_dir", None), getattr(ctx, "levels", {}),
                              self.dt, self.rank_by)
        out, seen = [], {}
        for i, s in enumerate(self.scenarios):
            scenario = Scenario.parse(s, f"{key}.scenarios[{i}]", ctx)
            folded = scenario.name.casefold()        # traces/<scenario>/ is a folder
            if folded in seen:
                j = seen[folded]
                other = out[j].name
                case = "" if other == scenario.name else (
                    f" as '{other}'; names that differ only in case are one folder on macOS and "
                    "Windows")
                raise RecipeError(f"{key}.scenarios[{i}].name: scenario name '{scenario.name}' "
                                  f"is used twice (also scenarios[{j}]{case})")
            seen[folded] = i
            out.append(scenario)
        checked = self.replace(scenarios=tuple(out))
        check_work(checked, None, f"{key}.sweep.runs")
        return checked
