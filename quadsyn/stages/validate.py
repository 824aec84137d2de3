"""The validate stage: every scenario x controller flown in closed loop; metrics, traces, report."""

from __future__ import annotations

from pathlib import Path

from ..artifacts import check_output, read_yaml, staged_dir, write_json
from ..controllers import REGISTRY
from ..errors import QuadsynError, RecipeError
from ..recipe import Recipe, Scenario
from ..report.metrics import run_metrics
from ..sim.closed_loop import simulate
from ..sim.plants import PlantSource
from .common import stage_dir


def load_controllers(recipe: Recipe, folder: Path | None, out: Path | None) -> dict[str, dict]:
    """The synthesized artifacts the scenarios need, read from ``folder``."""
    if folder is None:
        folder = stage_dir(recipe, "synthesize",
                           None if out is None else Path(out).parent / "synthesize")
    names = sorted({c for s in recipe.validate.scenarios for c in s.controllers})
    arts = {}
    for name in names:
        path = Path(folder) / f"{name}.yaml"
        if not path.is_file():
            raise RecipeError(f"{path}: controller '{name}' has not been synthesized "
                              "(run quadsyn synthesize first, or pass --controllers)")
        arts[name] = read_yaml(path, error=RecipeError)
        want = recipe.controller(name).type
        if arts[name].get("type") != want:
            raise RecipeError(f"{path}: is a {arts[name].get('type')!r} controller but the recipe "
                              f"says {want!r}; synthesize again")
    return arts


def make_plant(scenario: Scenario, recipe: Recipe, artifacts: dict):
    """The scenario's plant, built from its parsed spec."""
    models = {n: artifacts[n]["model"] for n in scenario.controllers if "model" in artifacts[n]}
    return scenario.plant.make(PlantSource(f"{scenario.key}.plant", recipe.model, models))


def simulate_scenario(recipe: Recipe, scenario: Scenario, artifacts: dict, dt: float):
    """Yield (controller name, SimResult, metrics) for every controller of the scenario.

    The recipe loader has checked that every controller commands the plant's level.
    """
    plant = make_plant(scenario, recipe, artifacts)
    reference = scenario.reference.make()
    x0 = scenario.initial.state(plant)
    for name in scenario.controllers:
        art = artifacts[name]
        controller = REGISTRY[art["type"]].build(art)
        result = simulate(plant, controller, reference, x0, scenario.duration_s, dt)
        yield name, result, run_metrics(result, art, plant, scenario.steady_after_s)


def run_validate(recipe: Recipe, controllers: Path | None = None, out: Path | None = None) -> Path:
    """Fly every scenario; write metrics.json, traces/*.csv and report.html."""
    target = check_output(stage_dir(recipe, "validate", out))   # refused before any work
    if recipe.validate is None:
        raise RecipeError(f"{recipe.path}: has no validate section")
    artifacts = load_controllers(recipe, controllers, out)
    metrics = {"scenarios": {}}
    runs = {}
    for scenario in recipe.validate.scenarios:
        entry = {"plant": scenario.plant_kind, "duration_s": scenario.duration_s,
                 "steady_after_s": scenario.steady_after_s, "controllers": {}}
        try:
            for name, result, m in simulate_scenario(recipe, scenario, artifacts,
                                                     recipe.validate.dt):
                entry["controllers"][name] = m
                runs[(scenario.name, name)] = result
        except QuadsynError as exc:
            raise type(exc)(f"{recipe.path}: {exc}") from None
        metrics["scenarios"][scenario.name] = entry
    from ..report.validate_report import validate_report
    page = validate_report(recipe, artifacts, metrics, runs)
    with staged_dir(target) as tmp:
        write_json(tmp / "metrics.json", metrics)
        (tmp / "traces").mkdir()
        for (scen, name), result in runs.items():
            result.to_dataframe().to_csv(tmp / "traces" / f"{scen}__{name}.csv", index=False,
                                         float_format="%.6g")
        (tmp / "report.html").write_text(page)
    return target
