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

from .errors import RecipeError
from .sim.plants import parse_plant, plant_initial, plant_level
from .sim.references import parse_reference
from .spec import (
    Spec,
    choice,
    identifier,
    integer,
    internal,
    mapping,
    names,
    nested,
    number,
    option,
    required,
    short,
)


@dataclass(frozen=True)
class ValidateContext:
    """What a scenario's checks see of the rest of the recipe."""

    base_dir: Path | None = None
    levels: Mapping[str, str] = field(default_factory=dict)   # controller name -> its level
    dt: float = 0.01


MAX_STEPS = 2_000_000        # integration steps per run: about a minute of simulation


def _initial(value, key):
    if value == "from_log":
        return value
    return mapping()(value, key)


@dataclass(frozen=True)
class Scenario(Spec):
    """One ``validate.scenarios`` entry. ``steady_after_s`` defaults to a third of the duration;
    ``plant``, ``reference`` and ``initial`` hold their parsed specs after loading."""

    name: str = required(identifier())
    duration_s: float = required(number(positive=True, maximum=3600.0,
                                        why="one simulated hour at most"))
    reference: Any = required(mapping())
    initial: Any = required(_initial)
    controllers: tuple = required(names())
    plant: Any = option(lambda v, k: v, "model")
    steady_after_s: float | None = option(number(nonnegative=True), None)
    compare: str = option(choice("none", "flown"), "none")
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
        return self.replace(plant=plant, reference=reference, initial=initial,
                            steady_after_s=steady, key=key)


@dataclass(frozen=True)
class SweepSpec(Spec):
    """``validate.sweep: {runs, seed}``: every scenario x controller flown ``runs`` times, draw i
    seeded from (recipe, scenario, i, seed) (:func:`quadsyn.sim.sweep.draw_seed`)."""

    runs: int = option(integer(minimum=1), 20)
    seed: int = option(integer(minimum=0), 0)


def _scenarios(value, key):
    if not isinstance(value, list) or not value:
        raise RecipeError(f"{key} should be a non-empty list of scenarios but is {short(value)}")
    return value


@dataclass(frozen=True, kw_only=True)
class ValidateConfig(Spec):
    """The ``validate`` section: ``dt`` [s] (the integration step) and the scenarios."""

    dt: float = option(number(positive=True, minimum=1e-5, maximum=0.1,
                              why="s; the integration step of a flight-control simulation"), 0.01)
    scenarios: tuple = required(_scenarios)
    sweep: SweepSpec | None = option(nested(SweepSpec), None)

    def check(self, key: str, ctx: ValidateContext | None):
        ctx = ValidateContext(getattr(ctx, "base_dir", None), getattr(ctx, "levels", {}),
                              self.dt)
        out, seen = [], {}
        for i, s in enumerate(self.scenarios):
            scenario = Scenario.parse(s, f"{key}.scenarios[{i}]", ctx)
            if scenario.name in seen:
                raise RecipeError(f"{key}.scenarios[{i}].name: scenario name '{scenario.name}' "
                                  f"is used twice (also scenarios[{seen[scenario.name]}])")
            seen[scenario.name] = i
            out.append(scenario)
        return self.replace(scenarios=tuple(out))
