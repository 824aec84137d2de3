"""The identify stage: fit the velocity model to the recipe's logs; model, metrics, report."""

from __future__ import annotations

import datetime
import hashlib
import re
import warnings
from pathlib import Path

from .. import __version__, progress
from ..artifacts import artifact_path, check_output, sha256, staged_dir, write_json, write_yaml
from ..errors import LogError, ModelError, RecipeError
from ..identify.adequacy import adequacy, body_demand, excitation
from ..identify.baselines import baselines
from ..identify.closed_loop import detect
from ..identify.disturbance import gauss_markov
from ..identify.fit import DELAY_STEP_S, IdentifyOptions, hold_out, identify
from ..identify.freerun import pooled_metrics
from ..identify.plausibility import plausibility_warnings
from ..identify.residuals import correlations
from ..identify.spectral import spectral_blocks
from ..logs.flightlog import DataWarning
from ..logs.readers import read_entry
from ..models.equations import equations_block
from ..models.model_file import FORMAT as MODEL_FORMAT
from ..recipe import LogEntry, Recipe
from .common import stage_dir


def run_identify(recipe: Recipe, logs: list[Path] | None = None, out: Path | None = None) -> Path:
    """Fit the velocity model to the recipe's logs (or ``logs``); write model, metrics, report."""
    target = check_output(stage_dir(recipe, "identify", out))   # refused before any work
    cfg = recipe.identify
    if cfg is None:
        raise RecipeError(f"{recipe.path}: has no identify section")
    if logs:
        entries = [LogEntry(Path(p), cfg.format, cfg.columns, cfg.variables, cfg.topics,
                            cfg.time, key="--log", instances=cfg.instances,
                            fields=cfg.fields) for p in logs]
    else:
        entries = list(cfg.log_entries)
    paths = [e.path for e in entries]
    progress.note(f"identify: fitting the model to {len(paths)} log(s) "
                  f"({', '.join(Path(p).name for p in paths)})")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DataWarning)
        train = [read_entry(e) for e in entries]
        val = [read_entry(e) for e in cfg.validation_entries]
        hashes = _distinct_logs(entries + list(cfg.validation_entries))
        if not val:
            train, val = hold_out(train, cfg.holdout)
            for log in train + val:
                if log.n < 20:
                    raise LogError(f"{log.source}: too short to hold out {cfg.holdout:.0%} "
                                   f"({log.n} samples)")
        feedback = detect(train)
        for f in feedback:
            f["message"] += (" (estimator instrumental: the desired trajectory is used as the "
                             "instrument on every axis it moves)" if cfg.estimator == "instrumental"
                             else " (identify.estimator: instrumental uses the desired trajectory "
                             "as an instrument)")
            warnings.warn(f["message"], DataWarning, stacklevel=2)
        opts = IdentifyOptions(cfg.structure, cfg.filter_lambda, cfg.delay, cfg.refine,
                               recipe.dx, recipe.dy, estimator=cfg.estimator)
        if cfg.delay_max_s is not None:
            opts.delay_max_s = cfg.delay_max_s
        result = identify(train, opts)
        try:
            result.model.check_invertible("identified model")
        except ModelError as exc:
            raise LogError(f"{', '.join(map(str, paths))}: {exc}") from None
        plausibility_warnings(result.model, f"the model identified from "
                                            f"{', '.join(map(str, paths))}")
        train_m, train_sims = pooled_metrics(result.model, train)
        val_m, val_sims = pooled_metrics(result.model, val)
    notes = [str(w.message) for w in caught if issubclass(w.category, DataWarning)]
    for n in notes:
        warnings.warn(n, DataWarning, stacklevel=2)

    # every path written is relative to the identify folder (quadsyn.artifacts.artifact_path)
    sources = [{"path": artifact_path(p, target), "sha256": h}
               for p, h in zip(paths + list(cfg.validation_logs), hashes)]
    model_doc = result.model.to_dict()
    model_doc["stderr"] = result.stderr
    model_doc["stderr_delay_s"] = result.stderr_delay
    if result.model.is_second_order:
        model_doc["stderr_J2"] = result.identifiability.get("stderr_J2")
    model_doc["filter_lambda"] = cfg.filter_lambda
    model_doc["estimator"] = cfg.estimator
    model_doc["delay_search"] = {"mode": cfg.delay if isinstance(cfg.delay, str) else "fixed",
                                 "min_s": 0.0, "max_s": opts.delay_max_s,
                                 "grid_step_s": DELAY_STEP_S}
    if cfg.disturbance == "gauss_markov":
        model_doc["disturbance"] = gauss_markov(result.model, train)
    elif cfg.disturbance == "spectral":
        model_doc["disturbance"], model_doc["sensing"] = spectral_blocks(result.model, train)
    model_doc["equations"] = equations_block(result.model)
    model_doc["sources"] = sources
    model_doc["format"] = MODEL_FORMAT
    metrics = {"train": train_m, "validation": val_m,
               "identifiability": result.identifiability, "warnings": notes,
               "baselines": baselines(train, val),
               "residuals": {"train": correlations(train, train_sims),
                             "validation": correlations(val, val_sims)},
               "closed_loop": feedback, "estimator": cfg.estimator,
               "delay_search": model_doc["delay_search"]}
    # the messages and per-log blocks name each log as the recipe resolved it; written, they
    # name it relative to the identify folder too
    model_doc["excitation"] = excitation(train)
    metrics["adequacy"] = adequacy(metrics, val, val_sims, model_doc["excitation"],
                                   scenario_demands(recipe))
    metrics = relative_paths(metrics, paths + list(cfg.validation_logs), target)
    notes = metrics["warnings"]
    from ..provenance import file_sha256, git_commit
    header = {"recipe": recipe.name, "recipe_path": artifact_path(recipe.path, target),
              "quadsyn": __version__,
              "recipe_sha256": file_sha256(recipe.path), "git_commit": git_commit(),
              "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
              "sources": sources}
    from ..report.identify_report import identify_report
    page = identify_report(result, metrics, train, train_sims, val, val_sims, notes, header,
                           model_doc)
    with staged_dir(target) as tmp:
        write_yaml(tmp / "model.yaml", model_doc)
        if result.model.is_second_order:
            reduced = result.model.first_order().to_dict()
            reduced["reduced_from"] = {"structure": "second_order",
                                       "method": model_doc["first_order_reduction"]["method"]}
            reduced["equations"] = equations_block(result.model.first_order())
            reduced["sources"] = sources
            reduced["format"] = MODEL_FORMAT
            write_yaml(tmp / "first_order.yaml", reduced)
        write_json(tmp / "metrics.json", metrics)
        (tmp / "report.html").write_text(page)
    return target


def scenario_demands(recipe: Recipe) -> dict:
    """Scenario name -> the body-frame velocity range its reference asks for
    (:func:`quadsyn.identify.adequacy.body_demand`, on a 0.01 s grid)."""
    import numpy as np
    out = {}
    for sc in recipe.validate.scenarios if recipe.validate is not None else ():
        t = np.linspace(0.0, sc.duration_s, max(2, int(round(sc.duration_s / 0.01)) + 1))
        p, dp, _ = sc.reference.make().eval(t)
        out[sc.name] = body_demand(p, dp)
    return out


def relative_paths(obj, paths, folder):
    """``obj`` (dicts, lists, strings; keys too) with every occurrence of each of ``paths`` as
    a string (how the readers name a log in messages) replaced by its path relative to
    ``folder`` (:func:`quadsyn.artifacts.artifact_path`), in one pass, whole paths only."""
    subs = {str(p): artifact_path(p, folder) for p in paths}
    if not subs:
        return obj
    pattern = re.compile(r"(?<![\w./\\-])(" + "|".join(
        re.escape(k) for k in sorted(subs, key=len, reverse=True)) + ")")

    def fix(v):
        if isinstance(v, str):
            return pattern.sub(lambda m: subs[m.group(1)], v)
        if isinstance(v, dict):
            return {fix(k): fix(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [fix(x) for x in v]
        return v
    return fix(obj)


def _distinct_logs(entries) -> list[str | None]:
    """The content hash of each log entry; a log given twice (by content, whatever its name) is
    a LogError naming both entries: fitting on two copies halves the variance the standard
    errors see (they shrink by sqrt(2)), and validating on a training log is no validation."""
    seen: dict[str, str] = {}
    out = []
    for e in entries:
        h = _source_hash(Path(e.path))
        name = f"{e.key} ({e.path})" if e.key != "--log" else f"--log {e.path}"
        if h is not None and h in seen:
            raise LogError(f"{name} holds the same log as {seen[h]} (sha256 {h[:12]}): give "
                           "each flight once (a copy shrinks the standard errors by sqrt(2) "
                           "without adding data)")
        if h is not None:
            seen[h] = name
        out.append(h)
    return out


def _source_hash(path: Path) -> str | None:
    """sha256 of a log file; of a ROS 2 bag folder, over its files' names and hashes."""
    if path.is_file():
        return sha256(path)
    if path.is_dir():
        h = hashlib.sha256()
        for f in sorted(q for q in path.rglob("*") if q.is_file()):
            h.update(f"{f.relative_to(path)}:{sha256(f)}\n".encode())
        return h.hexdigest()
    return None
