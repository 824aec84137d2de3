"""One seeded draw of one scenario x controller: the plant with its mismatch, latency,
disturbance, wind, sensor and loop jitter, flown in closed loop; and the sweep's task function.

Draw ``index`` of seed ``seed`` takes its random numbers from
:func:`quadsyn.sim.sweep.draw_seed` (recipe name, scenario name, index, seed), one child stream
per element (:func:`quadsyn.sim.perturbations.streams`), so every controller of a scenario meets
the same draw, and the draw is the same on any backend. :func:`fly_task` is what sweep workers
import: a task carries the recipe path, the controllers folder and names, never live objects.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from ..controllers.artifact import build_controller, read_controller
from ..errors import RecipeError
from ..evaluate.metrics import extrapolation, run_metrics
from ..evaluate.replay_band import draw_record
from ..evaluate.trace_errors import error_metrics, logged_error, logged_metrics
from ..models.model_file import read_model_file
from ..sim.closed_loop import simulate
from ..sim.perturbations import realize, streams
from ..sim.plants import PlantSource, with_latency
from ..sim.sweep import draw_seed

SWEEP_METRICS = ("rmse", "steady_rmse", "max_abs_error", "steady_max_abs_error",
                 "logged_rmse", "logged_steady_rmse")     # logged_*: with a sensor only


def plant_source(scenario, recipe, artifacts: dict) -> PlantSource:
    """The design model the scenario's plant is built from: the recipe's model file, else the
    model the scenario's first velocity controller was synthesized on (with the model.yaml its
    ``model_source.path`` names, when that file is still there)."""
    key = f"{scenario.key}.plant"
    if recipe.model is not None:
        return PlantSource.from_file(key, Path(recipe.model))
    names = [n for n in scenario.controllers if "model" in artifacts[n]]
    if not names:
        return PlantSource(key)
    paths = {n: (artifacts[n].get("model_source") or {}).get("path") for n in names}
    first = names[0]
    p = paths[first]
    full = read_model_file(p) if p and Path(p).is_file() else None
    missing = None if full is not None or not p else (
        f"{key}: needs the model.yaml controller {first} was synthesized from ({p}; its "
        "model_source.path), which does not exist: keep the identify folder beside "
        "synthesize, or synthesize again")
    return PlantSource(key, artifacts[first]["model"], f"controller {first}", full, missing)


def make_plant(scenario, recipe, artifacts: dict, rngs: dict | None = None):
    """The scenario's plant for one draw (mismatch drawn from ``rngs['mismatch']``, latency
    added); ``rngs`` None: the nominal plant."""
    spec = scenario.plant
    source = plant_source(scenario, recipe, artifacts)
    factors, rng = None, None
    if rngs is not None and getattr(spec, "mismatch", None) is not None:
        rng = rngs["mismatch"]
        factors = None if spec.mismatch.from_stderr else spec.mismatch.draw(rng)
    plant = spec.make(source, factors, rng)
    return with_latency(plant, getattr(spec, "latency_s", 0.0)), factors




def _identified_block(scenario, recipe, artifacts: dict, name: str, how: str) -> dict | None:
    """The model.yaml block ``name`` a plant option ``name: identified`` reads (None when off)."""
    spec = scenario.plant
    if getattr(spec, name, "none") != "identified":
        return None
    block = spec.disturbance_block(plant_source(scenario, recipe, artifacts), name)
    if not block:
        raise RecipeError(f"{scenario.key}.plant.{name}: identified, but the model.yaml has no "
                          f"{name} block (identify with disturbance: {how})")
    return block


def fly(recipe, scenario, artifacts: dict, name: str, index: int = 0, seed: int = 0):
    """(SimResult, metrics, plant) of draw ``index`` of ``seed`` for controller ``name``."""
    rngs = streams(draw_seed(recipe.name, scenario.name, index, seed))
    plant, factors = make_plant(scenario, recipe, artifacts, rngs)
    art = artifacts[name]
    controller = build_controller(name, art, checked=True)   # read by read_controller
    dt = recipe.validate.dt
    n_steps = int(round(scenario.duration_s / dt))
    spec = scenario.plant
    block = _identified_block(scenario, recipe, artifacts, "disturbance",
                              "gauss_markov or spectral")
    sensing = _identified_block(scenario, recipe, artifacts, "sensing", "spectral")
    real = realize(spec, rngs, n_steps, dt, controller.period, scenario.duration_s, block,
                   sensing)
    x0 = scenario.initial.state(plant)
    result = simulate(plant, controller, scenario.reference.make(), x0, scenario.duration_s, dt,
                      samples=real.samples, input_disturbance=real.input_disturbance,
                      wind=real.wind, sensor=real.sensor)
    metrics = run_metrics(result, art, plant, scenario.steady_after_s)
    source = plant_source(scenario, recipe, artifacts).model_yaml
    beyond = extrapolation(result.control_u, result.input_names,
                           (source or {}).get("excitation"))
    if beyond:
        metrics["extrapolation"] = beyond
    if result.control_pose is not None:
        metrics.update(logged_metrics(result, scenario.steady_after_s))
    if factors:
        metrics["mismatch"] = factors
    return result, metrics, plant


@lru_cache(maxsize=8)
def _loaded(recipe_path: str, controllers_dir: str):
    from ..recipe import load_recipe
    recipe = load_recipe(recipe_path)
    names = sorted({c for s in recipe.validate.scenarios for c in s.controllers})
    arts = {n: read_controller(Path(controllers_dir) / f"{n}.yaml") for n in names}
    return recipe, arts


def fly_task(task: tuple) -> dict:
    """Sweep task ``(recipe path, controllers folder, scenario, controller, index, seed)``:
    the draw's sweep metrics ({metric: {axis: value}}) plus ``diverged``."""
    recipe_path, folder, scen, name, index, seed = task
    recipe, arts = _loaded(str(recipe_path), str(folder))
    scenario = next(s for s in recipe.validate.scenarios if s.name == scen)
    result, m, _ = fly(recipe, scenario, arts, name, int(index), int(seed))
    if m["diverged"]:
        raise FloatingPointError("the closed loop diverged (non-finite state)")
    out = {k: m[k] for k in SWEEP_METRICS if k in m}
    if scenario.compare == "flown":              # the band the flight is drawn against
        t, e = logged_error(result)
        out["band"] = draw_record(t, e, scenario.duration_s, scenario.steady_after_s)
    return out


def flown_metrics(scenario, dt: float) -> dict:
    """The logged flight's own errors (``compare: flown``) over the simulation's windows."""
    t = np.arange(int(round(scenario.duration_s / dt)) + 1) * dt
    e = scenario.reference.flown_error(t)
    keep = np.all(np.isfinite(e), axis=1)
    out = error_metrics(t[keep], e[keep], scenario.steady_after_s)
    rec = draw_record(t[keep], e[keep], scenario.duration_s, scenario.steady_after_s)
    out["trace"] = rec["trace"].astype(float).tolist()
    out["spectrum"] = rec["spectrum"].tolist()
    return out
