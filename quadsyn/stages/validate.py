"""The validate stage: every scenario x controller flown in closed loop; metrics, traces, report."""

from __future__ import annotations

import datetime
import io
import warnings
from contextlib import nullcontext
from pathlib import Path

import pandas as pd

from .. import progress
from ..artifacts import check_output, staged_dir, write_json
from ..checks import short
from ..controllers.artifact import read_controller
from ..errors import DrawsFailed, QuadsynError, RecipeError, ReplayWarning
from ..evaluate.metrics_file import FORMAT as METRICS_FORMAT
from ..evaluate.metrics_file import trace_path
from ..evaluate.replay_band import summarize_band
from ..evaluate.sweep_stats import calibration, paired_ranking, summarize
from ..recipe import Recipe, Scenario
from ..scenario import check_work
from ..sim.sweep import CONNECT_TIMEOUT_S, DrawPool
from ..spec import digest
from .common import stage_dir
from .fly import (
    SWEEP_METRICS,
    Flight,
    build_controller,
    flights,
    flown_metrics,
    fly,
)
from .fly_batch import fly_draws, sweep_batches
from .synthesize import entry_digests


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
        arts[name] = read_controller(path)
        if arts[name].get("name") != name:
            raise RecipeError(f"{path}: names the controller "
                              f"{short(arts[name].get('name'))} but the recipe's is "
                              f"'{name}'; synthesize again")
        want = recipe.controller(name).type
        if arts[name].get("type") != want:
            raise RecipeError(f"{path}: is a {arts[name].get('type')!r} controller but the recipe "
                              f"says {want!r}; synthesize again")
    check_recipe_entries(recipe, arts, Path(folder))
    return arts


def check_recipe_entries(recipe: Recipe, arts: dict[str, dict], folder: Path) -> None:
    """Refuse an artifact synthesized from another recipe entry than ``recipe``'s (another
    recipe's run, an entry edited since, or an earlier controller it used that changed)."""
    uses = {}
    for name in {c.name for c in recipe.controllers} & set(arts):
        entry = arts[name].get("recipe_entry")
        if entry is None:
            raise RecipeError(f"{folder / (name + '.yaml')}: has no recipe_entry (written by an "
                              "older quadsyn, or edited): synthesize again")
        uses[name] = tuple(entry.get("uses", ()))
    for used in list(uses.values()):      # what they used must come from this recipe too
        for u in used:
            if u not in uses:
                path = folder / f"{u}.yaml"
                art = read_controller(path) if path.is_file() else {}
                uses[u] = tuple((art.get("recipe_entry") or {}).get("uses", ()))
    expected = entry_digests(recipe, uses)
    for name in sorted(set(uses) & set(arts)):
        got = arts[name]["recipe_entry"]["sha256"]
        if got != expected[name]:
            used = ", ".join(uses[name])
            raise RecipeError(
                f"{folder / (name + '.yaml')}: was synthesized from a different entry than "
                f"{recipe.path} {recipe.controller(name).key} (recipe_entry.sha256 "
                f"{got[:12]}… but the recipe gives {expected[name][:12]}…"
                + (f"; it was built on {used}" if used else "")
                + "): another recipe's run, or the entry changed since; synthesize again")


def simulate_scenario(flight: Flight, seed: int = 0, step=lambda label, done=False: None):
    """Yield (controller name, SimResult, metrics) for every controller of the flight's
    scenario, each flown on draw 0 of ``seed`` (the nominal plant when the plant has no random
    options).

    The recipe loader has checked that every controller commands the plant's level.
    """
    scenario = flight.scenario
    for name in scenario.controllers:
        step(f"{scenario.name} × {name}")              # progress: the run being flown
        result, metrics, _ = fly(flight, name, 0, seed)
        step(f"{scenario.name} × {name}", done=True)
        yield name, result, metrics


def law_agreements(scenario: Scenario, artifacts: dict) -> dict:
    """Per controller of a ``compare: flown`` scenario, whether it flies the logged law
    (:mod:`quadsyn.sim.law_agreement`); a warning names each one that does not."""
    from ..sim.law_agreement import disagreement_message, law_agreement
    log, ref = scenario.reference.log(), scenario.reference.make()
    out = {}
    for name in scenario.controllers:
        agreement = law_agreement(build_controller(name, artifacts[name], checked=True), log,
                                  ref)
        if agreement is None:
            continue
        out[name] = agreement
        if not agreement["agrees"]:
            warnings.warn(disagreement_message(scenario.name, name, log.source, agreement),
                          ReplayWarning, stacklevel=2)
    return out


def flight_plan(scenario: Scenario) -> str:
    """Digest of what a scenario flies apart from its plant (reference, initial state, duration,
    controllers, steady window, a C implementation): scenarios that share it differ only in
    the plant."""
    plan = {"reference": scenario.reference, "initial": scenario.initial,
            "duration_s": scenario.duration_s, "controllers": scenario.controllers,
            "steady_after_s": scenario.steady_after_s}
    if scenario.implementation != "python":      # the C step is not the Python one flown
        plan["implementation"] = scenario.implementation
    return digest(plan)


def report_date() -> str:
    """The date line of a report (the one wall-clock value of a page besides its timings)."""
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")


def sweep_tasks(recipe: Recipe, runs: int, seed: int) -> list[tuple]:
    """Every scenario x controller x draw as ``(scenario, controller, draw, seed)``, the rows
    of the draws table (names and numbers only: what they fly travels as the sweep's content);
    the sweep ships them in batches (:func:`quadsyn.stages.fly_batch.sweep_batches`), or one
    by one to :func:`quadsyn.stages.fly.fly_task`."""
    return [(s.name, c, i, seed)
            for s in recipe.validate.scenarios for c in s.controllers for i in range(runs)]


def run_sweep(recipe: Recipe, artifacts: dict, runs: int, seed: int,
              pool: DrawPool | str = "serial", content: dict | None = None):
    """(draws table, {scenario: {controller: summary}}) of the sweep on ``pool`` (a backend
    name: a pool opened for it); ``content`` the recipe's :func:`flights` when already built.
    Its progress goes through :mod:`quadsyn.progress` (silent unless the command line
    installed a reporter)."""
    import pandas as pd
    tasks = sweep_tasks(recipe, runs, seed)
    content = content if content is not None else flights(recipe, artifacts)
    batches = sweep_batches(content, recipe, runs, seed)     # a task: a run of draws
    sizes = [b[3] - b[2] for b in batches]
    with (DrawPool(pool) if isinstance(pool, str) else nullcontext(pool)) as p:
        with progress.counter(f"sweep ({p.backend})", len(tasks)) as tick:
            done = p.run(fly_draws, batches, content, progress=tick, sizes=sizes)
    draws = [d for rec, n in zip(done, sizes)                  # a task lost whole (a killed
             for d in (rec["value"] if rec["ok"] else [rec] * n)]   # worker): each draw fails
    rows, groups = [], {}
    for task, d in zip(tasks, draws):
        scen, name, i, s = task
        row = {"scenario": scen, "controller": name, "draw": i, "seed": s, "ok": d["ok"],
               "error": "" if d["ok"] else f"{d['error']} ({d.get('where', '')})"}
        for m in SWEEP_METRICS:
            for axis, v in ((d.get("value") or {}).get(m) or {}).items():
                row[f"{m}_{axis}"] = v
        rows.append(row)
        groups.setdefault(scen, {}).setdefault(name, []).append(d)
    def present(ds):                     # logged_* only where the plant has a sensor
        return [m for m in SWEEP_METRICS if any(m in (d.get("value") or {}) for d in ds)]
    summary = {scen: {name: summarize(ds, present(ds)) for name, ds in by.items()}
               for scen, by in groups.items()}
    for scenario in recipe.validate.scenarios:       # compare: flown: the band of traces
        for name, ds in groups.get(scenario.name, {}).items():
            recs = [d["value"]["band"] for d in ds if d["ok"] and "band" in d["value"]]
            if recs:
                summary[scenario.name][name]["band"] = summarize_band(
                    recs, scenario.duration_s, scenario.steady_after_s)
    return pd.DataFrame(rows), summary


def run_validate(recipe: Recipe, controllers: Path | None = None, out: Path | None = None,
                 runs: int | None = None, backend: str = "local",
                 scheduler: str | None = None, workers: int | None = None, *,
                 connect_timeout: float = CONNECT_TIMEOUT_S, allow_failed_draws: int = 0,
                 pool: DrawPool | None = None) -> Path:
    """Fly every scenario; write metrics.json, traces/<scenario>/<controller>.csv and
    report.html (and, for a sweep of ``runs`` draws per scenario x controller, draws.csv and the
    metrics' ``sweep`` blocks).

    A sweep's pool (``pool``, else one of ``backend``) is opened before the first flight, so
    a cluster that cannot run it is refused (ClusterError) before any work. More than
    ``allow_failed_draws`` failed draws raise :class:`DrawsFailed` once everything is written.
    """
    target = check_output(stage_dir(recipe, "validate", out))   # refused before any work
    if recipe.validate is None:
        raise RecipeError(f"{recipe.path}: has no validate section")
    check_work(recipe.validate, runs, "--runs")
    folder = controllers if controllers is not None else stage_dir(
        recipe, "synthesize", None if out is None else Path(out).parent / "synthesize")
    artifacts = load_controllers(recipe, folder, None)
    sweep = recipe.validate.sweep
    seed = sweep.seed if sweep is not None else 0
    if runs is None and sweep is not None:
        runs = sweep.runs
    from ..provenance import provenance
    metrics = {"provenance": provenance(recipe, artifacts, target), "scenarios": {},
               "format": METRICS_FORMAT}
    runs_out = {}
    total = sum(len(s.controllers) for s in recipe.validate.scenarios)
    opened = nullcontext(pool) if pool is not None or not runs else DrawPool(
        backend, scheduler=scheduler, workers=workers, connect_timeout=connect_timeout)
    table = None
    with opened as draw_pool:
        try:
            content = flights(recipe, artifacts)
        except QuadsynError as exc:
            raise type(exc)(f"{recipe.path}: {exc}") from None
        with progress.task("validate", total) as step:
            for scenario in recipe.validate.scenarios:
                metrics["scenarios"][scenario.name] = _nominal(
                    recipe, content[scenario.name], seed, step, runs_out)
        if runs:
            table, summary = run_sweep(recipe, artifacts, runs, seed, draw_pool, content)
            for scen, by in summary.items():
                for name, block in by.items():
                    metrics["scenarios"][scen]["controllers"][name]["sweep"] = {
                        "seed": seed, **block}
            for scen, entry in metrics["scenarios"].items():
                entry["sweep_ranking"] = paired_ranking(table, scen, entry["rank_by"])
                if entry.get("flown"):
                    entry["calibration"] = {n: calibration(entry["flown"], c["sweep"])
                                            for n, c in entry["controllers"].items()
                                            if c.get("sweep")}
    from ..report.validate_report import validate_report
    # the page is drawn from the traces as written, so quadsyn report rebuilds it exactly
    csv = {k: r.to_dataframe().to_csv(index=False, float_format="%.6g")
           for k, r in runs_out.items()}
    traces = {k: pd.read_csv(io.StringIO(text)) for k, text in csv.items()}
    page = validate_report(metrics, artifacts, traces, report_date(), draws=table)
    with staged_dir(target) as tmp:
        write_json(tmp / "metrics.json", metrics)
        if table is not None:
            table.to_csv(tmp / "draws.csv", index=False, float_format="%.6g")
        (tmp / "traces").mkdir()
        for (scen, name), text in csv.items():
            path = trace_path(tmp, scen, name)
            path.parent.mkdir(exist_ok=True)
            path.write_text(text)
        (tmp / "report.html").write_text(page)
    if table is not None:
        _check_failures(table, target, allow_failed_draws)
    return target


def _nominal(recipe: Recipe, flight: Flight, seed: int, step, runs_out: dict) -> dict:
    """The metrics entry of one scenario flown on draw 0 (its SimResults into ``runs_out``)."""
    scenario = flight.scenario
    entry = {"plant": scenario.plant_kind, "duration_s": scenario.duration_s,
             "steady_after_s": scenario.steady_after_s, "rank_by": scenario.rank_by,
             "flight_plan": flight_plan(scenario), "controllers": {}}
    if scenario.published:
        entry["published"] = scenario.published
    try:
        for name, result, m in simulate_scenario(flight, seed, step):
            entry["controllers"][name] = m
            runs_out[(scenario.name, name)] = result
        if scenario.compare == "flown":
            entry["flown"] = flown_metrics(scenario, recipe.validate.dt)
            entry["law_agreement"] = law_agreements(scenario, flight.artifacts)
    except QuadsynError as exc:
        raise type(exc)(f"{recipe.path}: {exc}") from None
    return entry


def _check_failures(table, target: Path, allowed: int) -> None:
    """DrawsFailed when more than ``allowed`` draws of the written sweep failed."""
    bad = table[~table["ok"]]
    if len(bad) > allowed:
        first = bad.iloc[0]
        raise DrawsFailed(
            f"{target}: {len(bad)} of {len(table)} sweep draws failed (more than the "
            f"{allowed} allowed by --allow-failed-draws); first: {first['scenario']} x "
            f"{first['controller']} draw {first['draw']} (seed {first['seed']}): "
            f"{first['error']}; the report lists them all")
