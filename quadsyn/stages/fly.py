"""One seeded draw of one scenario x controller: the plant with its mismatch, latency,
disturbance, wind, sensor and loop jitter, flown in closed loop; and the sweep's task function.

Draw ``index`` of seed ``seed`` takes its random numbers from
:func:`quadsyn.sim.sweep.draw_seed` (recipe name, scenario name, index, seed), one child stream
per element (:func:`quadsyn.sim.perturbations.streams`), so every controller of a scenario meets
the same draw, and the draw is the same on any backend.

A :class:`Flight` is everything a scenario's draws need with every file already read (the design
model, the plant's model.yaml, the reference's log or CSV, the controllers' artifacts):
:func:`flights` builds them in the client, the sweep sends them to its workers as content
(:mod:`quadsyn.sim.sweep`), and :func:`fly_task` flies one draw from them, reading no file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..controllers.artifact import build_controller
from ..errors import RecipeError
from ..evaluate.metrics import extrapolation, run_errors, run_metrics
from ..evaluate.replay_band import draw_record
from ..evaluate.trace_errors import error_metrics, logged_error, logged_metrics
from ..export.sil import CController, c_library
from ..models.model_file import read_model_file
from ..sim.closed_loop import simulate
from ..sim.perturbations import realize, streams
from ..sim.plants import PlantSource, with_latency
from ..sim.references import Reference
from ..sim.sweep import draw_seed

SWEEP_METRICS = ("rmse", "steady_rmse", "max_abs_error", "steady_max_abs_error",
                 "logged_rmse", "logged_steady_rmse")     # logged_*: with a sensor only


def plant_source(scenario, recipe, artifacts: dict) -> PlantSource:
    """The design model the scenario's plant is built from: the recipe's model file, else the
    model the scenario's first velocity controller was synthesized on (with the model.yaml its
    ``model_source.path`` names, when that file is still there)."""
    key = f"{scenario.key}.plant"
    own = getattr(scenario.plant, "resolved", None)
    if own is not None:                          # the plant's own path: read here, once
        return PlantSource.from_file(key, Path(own))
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


@dataclass(frozen=True)
class Flight:
    """What the draws of one scenario need, every file already read: the recipe's name (it
    seeds the draws) and ``dt``, the parsed scenario, its plant's design model (``source``), its
    built reference and the artifacts of the controllers it flies; for ``implementation: c``,
    the compiled C step of each (``c_libraries``, :class:`quadsyn.export.sil.CLibrary`: the
    library's bytes travel with the flight to a sweep's workers)."""

    recipe: str
    dt: float
    scenario: Any
    source: PlantSource
    reference: Reference
    artifacts: dict
    c_libraries: dict = field(default_factory=dict)


def flights(recipe, artifacts: dict) -> dict[str, Flight]:
    """One :class:`Flight` per scenario of the recipe's validate section (the C libraries of
    ``implementation: c`` scenarios built, once per controller)."""
    out, libs = {}, {}
    for s in recipe.validate.scenarios:
        c = {}
        if s.implementation == "c":
            for n in s.controllers:
                if n not in libs:
                    try:
                        libs[n] = c_library(n, artifacts[n])
                    except RecipeError as exc:
                        raise RecipeError(f"{s.key}.implementation: c: {exc}") from None
                c[n] = libs[n]
        out[s.name] = Flight(recipe.name, recipe.validate.dt, s,
                             plant_source(s, recipe, artifacts), s.reference.make(),
                             {n: artifacts[n] for n in s.controllers}, c)
    return out


def make_plant(flight: Flight, rngs: dict | None = None):
    """The scenario's plant for one draw (mismatch drawn from ``rngs['mismatch']``, latency
    added); ``rngs`` None: the nominal plant."""
    spec = flight.scenario.plant
    factors, rng = None, None
    if rngs is not None and getattr(spec, "mismatch", None) is not None:
        rng = rngs["mismatch"]
        factors = None if spec.mismatch.from_stderr else spec.mismatch.draw(rng)
    plant = spec.make(flight.source, factors, rng)
    return with_latency(plant, getattr(spec, "latency_s", 0.0)), factors


def _identified_block(flight: Flight, name: str, how: str) -> dict | None:
    """The model.yaml block ``name`` a plant option ``name: identified`` reads (None when off)."""
    scenario = flight.scenario
    spec = scenario.plant
    if getattr(spec, name, "none") != "identified":
        return None
    block = spec.disturbance_block(flight.source, name)
    if not block:
        raise RecipeError(f"{scenario.key}.plant.{name}: identified, but the model.yaml has no "
                          f"{name} block (identify with disturbance: {how})")
    return block


def fly(flight: Flight, name: str, index: int = 0, seed: int = 0):
    """(SimResult, metrics, plant) of draw ``index`` of ``seed`` for controller ``name``."""
    scenario = flight.scenario
    rngs = streams(draw_seed(flight.recipe, scenario.name, index, seed))
    plant, factors = make_plant(flight, rngs)
    art = flight.artifacts[name]
    controller = build_controller(name, art, checked=True)   # read by read_controller
    if scenario.implementation == "c":                        # its constants; C flies
        controller = CController(controller, flight.c_libraries[name])
    dt = flight.dt
    n_steps = int(round(scenario.duration_s / dt))
    spec = scenario.plant
    block = _identified_block(flight, "disturbance", "gauss_markov or spectral")
    sensing = _identified_block(flight, "sensing", "spectral")
    real = realize(spec, rngs, n_steps, dt, controller.period, scenario.duration_s, block,
                   sensing)
    x0 = scenario.initial.state(plant)
    result = simulate(plant, controller, flight.reference, x0, scenario.duration_s, dt,
                      samples=real.samples, input_disturbance=real.input_disturbance,
                      wind=real.wind, sensor=real.sensor)
    return result, draw_metrics(flight, art, result, plant, factors), plant


def draw_metrics(flight: Flight, art: dict, result, plant, factors: dict | None) -> dict:
    """The metrics of one flown draw (:func:`fly`'s, and the batched sweep's per draw)."""
    scenario = flight.scenario
    metrics = run_metrics(result, art, plant, scenario.steady_after_s)
    metrics["implementation"] = scenario.implementation
    beyond = extrapolation(result.control_u, result.input_names,
                           (flight.source.model_yaml or {}).get("excitation"))
    if beyond:
        metrics["extrapolation"] = beyond
    if result.control_pose is not None:
        metrics.update(logged_metrics(result, scenario.steady_after_s))
    if factors:
        metrics["mismatch"] = factors
    return metrics


def sweep_metrics(flight: Flight, result) -> dict:
    """The metrics a sweep keeps of a flown draw (those of :func:`draw_metrics` that
    :func:`sweep_record` reads), computed by the same functions: the batched sweep's path."""
    scenario = flight.scenario
    metrics, _ = run_errors(result, scenario.steady_after_s)
    if result.control_pose is not None:
        metrics.update(logged_metrics(result, scenario.steady_after_s))
    return metrics


def fly_task(content: dict, task: tuple) -> dict:
    """Sweep task ``(scenario, controller, index, seed)`` on ``content`` ({scenario:
    :class:`Flight`}): the draw's sweep metrics ({metric: {axis: value}}) plus ``band`` for
    ``compare: flown``."""
    scen, name, index, seed = task
    flight = content[scen]
    result, m, _ = fly(flight, name, int(index), int(seed))
    return sweep_record(flight, result, m)


def sweep_record(flight: Flight, result, m: dict) -> dict:
    """What a sweep keeps of a flown draw (:func:`fly_task`); FloatingPointError for a draw
    that diverged."""
    if m["diverged"]:
        raise FloatingPointError("the closed loop diverged (non-finite state)")
    out = {k: m[k] for k in SWEEP_METRICS if k in m}
    scenario = flight.scenario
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
