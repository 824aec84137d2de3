"""The typed ``metrics.json`` of validate, checked when ``quadsyn report`` reads it back.

The page of a run is rebuilt from its metrics.json, traces and controllers; the file is input
like any other. It is parsed by the recipe's machinery (:mod:`quadsyn.spec`): unknown keys are
refused with the closest name, missing ones named, and every number must be finite (a NaN or an
infinity anywhere is refused with its key path). ``format`` is :data:`FORMAT` (absent: 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import RecipeError
from ..spec import (
    Spec,
    block,
    format_version,
    identifier,
    number,
    option,
    optional,
    required,
    text,
)

FORMAT = 1


def trace_path(validate_dir, scenario: str, controller: str) -> Path:
    """``traces/<scenario>/<controller>.csv`` of a validate folder: a folder per scenario, so
    every (scenario, controller) pair has its own file (names hold no '/'; a flat
    ``<scenario>__<controller>.csv`` gave ``s`` x ``x__kin`` and ``s__x`` x ``kin`` one file)."""
    return Path(validate_dir) / "traces" / scenario / f"{controller}.csv"


_format = format_version(FORMAT, "metrics files", "validate")


def named(check):
    """A mapping of user-chosen names to values that ``check`` accepts."""
    def named_check(v, k):
        if not isinstance(v, dict):
            raise RecipeError(f"{k} should be a mapping of names but is {type(v).__name__}")
        for name, x in v.items():
            identifier()(name, f"{k}.{name}")
            check(x, f"{k}.{name}")
        return v
    return named_check


@dataclass(frozen=True)
class ScenarioMetrics(Spec):
    """One scenario's entry: its plant and windows, and each controller's metrics."""

    plant: str = required(text(), doc="the plant kind flown")
    duration_s: float = required(number(positive=True), doc="flight length [s]")
    steady_after_s: float = required(number(nonnegative=True), doc="start of the steady window")
    rank_by: str = required(text(), doc="the ranking criterion")
    controllers: dict = required(named(block()), doc="metrics per controller")
    published: dict | None = option(optional(block()), None, doc="the paper's figures")
    flown: dict | None = option(optional(block()), None, doc="the logged flight's errors")
    calibration: dict | None = option(optional(block()), None,
                                      doc="where the flight falls in each band")
    flight_plan: str | None = option(optional(text()), None,
                                     doc="digest of what the scenario flies but its plant "
                                         "(scenarios sharing it differ only in the plant)")
    sweep_ranking: dict | None = option(optional(block()), None,
                                        doc="paired wins over the sweep's draws, per controller")
    law_agreement: dict | None = option(optional(block()), None,
                                        doc="whether each controller flies the logged law")


@dataclass(frozen=True)
class MetricsFile(Spec):
    """``metrics.json`` of validate."""

    provenance: dict = required(block(), doc="recipe, models, logs and their sha256")
    scenarios: dict = required(named(lambda v, k: ScenarioMetrics.parse(v, k)),
                               doc="per scenario")
    format: int = option(_format, 1, doc="the metrics-file format (absent: 1)")


def check_metrics(doc, where: str) -> dict:
    """``doc`` (a metrics.json read from ``where``) checked; returned as read."""
    MetricsFile.parse(doc, f"{where}:")
    return doc
