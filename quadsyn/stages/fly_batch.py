"""A sweep's draws flown in batches: a task is a run of consecutive draws of one scenario x
controller, flown side by side in numpy (:mod:`quadsyn.sim.batch_loop`) where the scenario and
the controller have a batched form, else one at a time.

The rule (:func:`batched`): a draw is batched when its controller is a kinematic or
dynamic-compensation law on a decoupled model (:func:`quadsyn.controllers.batch_baseline.
batchable`) flown in Python, on the rigid body behind its velocity loop without motor lag
(:func:`quadsyn.sim.batch_plant.batchable_plants`), with any of wind, gusts, input disturbance,
sensor noise, the Kalman filter, latency, mismatch and loop jitter; identified sensing errors,
other plants and other controllers (the NMPCs, C implementations) fly one draw at a time,
in tasks of one draw, as before. Both give every draw the same numbers: its own seed and
streams, taken in the same order; a batched draw's traces and metrics equal its one-at-a-time
ones to rounding (``tests/stages/test_fly_batch.py``). A draw whose setup or flight fails is
recorded with its error and does not stop the others of its batch.

Batches are cut by draw index alone (:func:`sweep_batches`), never by the number of workers,
so the draws table is the same on one process, a local pool or a Dask cluster.
"""

from __future__ import annotations

import numpy as np

from ..controllers.base import closed_form_diagnostics
from ..sim.batch_loop import results, simulate_batch
from ..sim.batch_plant import BatchVelocityLoop, batchable_plants
from ..sim.batch_realize import realize_batch
from ..sim.blas_threads import one_blas_thread
from ..sim.perturbations import streams
from ..sim.sweep import _guarded, draw_seed
from .fly import (
    Flight,
    _identified_block,
    build_controller,
    fly_task,
    make_plant,
    sweep_metrics,
    sweep_record,
)

MAX_BATCH = 250                   # draws per task
BATCH_BYTES = 512e6               # what a batch task may hold in memory
BYTES_PER_STEP = 320              # per draw and integration step, measured (sweep_cost.py):
#   the pieces' schedule, the pose and command traces, the wind, the noise


def batched(flight: Flight, name: str) -> bool:
    """Whether draws of ``name`` in this scenario fly batched (the rule of the module)."""
    from ..controllers.batch_baseline import batchable
    scenario, spec = flight.scenario, flight.scenario.plant
    if scenario.implementation != "python" or getattr(spec, "sensing", "none") != "none":
        return False
    if flight.artifacts[name].get("type") not in ("kinematic", "dynamic_compensation"):
        return False
    try:
        plant, _ = make_plant(flight, None)
    except Exception:                 # the one-at-a-time path reports it per draw
        return False
    return batchable_plants([plant]) and batchable(
        build_controller(name, flight.artifacts[name], checked=True))


def batch_size(flight: Flight) -> int:
    """Draws per batch task of this scenario: :data:`MAX_BATCH`, fewer for long flights."""
    n = int(round(flight.scenario.duration_s / flight.dt)) + 1
    return int(max(1, min(MAX_BATCH, BATCH_BYTES // (BYTES_PER_STEP * n))))


def sweep_batches(content: dict, recipe, runs: int, seed: int) -> list[tuple]:
    """Tasks ``(scenario, controller, first, stop, seed, batched)`` covering every draw
    (``stop`` exclusive), in the order of :func:`quadsyn.stages.validate.sweep_tasks`."""
    out = []
    for s in recipe.validate.scenarios:
        flight = content[s.name]
        for c in s.controllers:
            size = batch_size(flight) if batched(flight, c) else 1
            out += [(s.name, c, i, min(i + size, runs), seed, size > 1)
                    for i in range(0, runs, size)]
    return out


def fly_draws(content: dict, task: tuple) -> list[dict]:
    """Sweep task ``(scenario, controller, first, stop, seed, batched)``: one record per draw,
    each as :func:`quadsyn.sim.sweep._guarded` makes it for :func:`fly_task`."""
    scen, name, first, stop, seed, as_batch = task
    draws = range(int(first), int(stop))
    if as_batch:
        try:
            return fly_batch(content[scen], name, draws, int(seed))
        except _NotBatchable:
            pass
    return [_guarded(lambda t: fly_task(content, t), (scen, name, i, seed)) for i in draws]


class _NotBatchable(Exception):
    """These draws have no batched form after all (found at setup): fly them one at a time."""


def fly_batch(flight: Flight, name: str, draws, seed: int, record: str = "pose",
              keep_results: bool = False, native: bool = True):
    """Records of ``draws`` (indices) of ``name`` flown as one batch (``keep_results``:
    ``(records, results)`` with each draw's SimResult, None for a draw that failed setup;
    ``record`` as :func:`quadsyn.sim.batch_loop.simulate_batch`'s; ``native``: the compiled
    plant step where it builds, else numpy)."""
    scenario, spec = flight.scenario, flight.scenario.plant
    art = flight.artifacts[name]
    controller = build_controller(name, art, checked=True)
    records: dict[int, dict] = {}
    ok, rngs, plants = [], [], []
    for i in draws:
        r = streams(draw_seed(flight.recipe, scenario.name, i, seed))
        rec = _guarded(lambda _, r=r: make_plant(flight, r), None)
        if not rec["ok"]:
            records[i] = rec
            continue
        ok.append(i)
        rngs.append(r)
        plants.append(rec["value"][0])
    results_by = {}
    if ok:
        from ..controllers.batch_baseline import BatchBaseline, batchable
        if not (batchable(controller) and batchable_plants(plants)):
            raise _NotBatchable
        dt = flight.dt
        n_steps = int(round(scenario.duration_s / dt))
        block = _identified_block(flight, "disturbance", "gauss_markov or spectral")
        try:
            real = realize_batch(spec, rngs, n_steps, dt, controller.period,
                                 scenario.duration_s, block)
            x0 = np.stack([scenario.initial.state(p) for p in plants])
            plant = BatchVelocityLoop(plants, native)
            with one_blas_thread():
                run = simulate_batch(plant, BatchBaseline(controller, len(ok)), flight.reference,
                                     x0, scenario.duration_s, dt, real["samples"],
                                     wind=real["wind"], sensor=real["sensor"],
                                     input_disturbance=real["input_disturbance"], record=record)
        except ValueError as exc:          # a case the batched loop does not model
            raise _NotBatchable from exc
        diag = closed_form_diagnostics()              # what the laws report at every step
        for i, res in zip(ok, results(run, plant, flight.reference, diag)):
            results_by[i] = res
            records[i] = _guarded(
                lambda _, res=res: sweep_record(flight, res, sweep_metrics(flight, res)), None)
    out = [records[i] for i in draws]
    return (out, [results_by.get(i) for i in draws]) if keep_results else out
