"""The verdict of a scenario: controllers ranked by a stated criterion, flags, one sentence.

The criterion is the scenario's ``rank_by`` (``METRIC.AXIS`` of :data:`quadsyn.scenario.
RANK_METRICS`, or ``settling_time_s``; lower is better; default the position RMSE over the
steady window). A run that diverged ranks last, as does one whose criterion is undefined (a
settling time that never comes). Constraint violations, solver failures and divergence are
flagged; the sentence names the winner, the margin to the next one and any flag it carries.
"""

from __future__ import annotations

import html
import math

import numpy as np

WINDOWED = ("steady_rmse", "transient_rmse", "transient_max_abs_error")
METRIC_WORDS = {"steady_rmse": "steady-state RMSE", "steady_max_abs_error": "steady-state "
                "maximum error", "rmse": "whole-run RMSE", "max_abs_error": "whole-run maximum "
                "error", "transient_rmse": "transient RMSE", "transient_max_abs_error":
                "transient maximum error", "settling_time_s": "settling time"}
AXIS_WORDS = {"position": "position", "x": "x", "y": "y", "z": "z", "psi": "yaw"}


def value(m: dict, key: str) -> float | None:
    """The metric ``key`` (``METRIC.AXIS`` or ``settling_time_s``) of one run's metrics, SI."""
    metric, _, axis = key.partition(".")
    if metric == "settling_time_s":
        return m.get("settling_time_s")
    block = (m.get("windows") or {}).get(metric) if metric in WINDOWED else m.get(metric)
    if block is None and metric == "steady_rmse":
        block = m.get("steady_rmse")                 # a top-level key, when a run carries one
    v = (block or {}).get(axis)
    return None if v is None or not math.isfinite(v) else float(v)


def describe(key: str) -> str:
    """``steady_rmse.position`` -> ``steady-state RMSE of position``."""
    metric, _, axis = key.partition(".")
    words = METRIC_WORDS.get(metric, metric)
    return f"{words} of {AXIS_WORDS.get(axis, axis)}" if axis else words


def unit_of(key: str) -> str:
    metric, _, axis = key.partition(".")
    return "s" if metric == "settling_time_s" else ("deg" if axis == "psi" else "m")


def shown(key: str, v: float | None) -> str:
    """A criterion value in its display unit (yaw in degrees)."""
    if v is None:
        return "never" if key == "settling_time_s" else "–"
    if key.endswith(".psi"):
        v = math.degrees(v)
    return f"{v:.4g} {unit_of(key)}"


def flags(m: dict) -> list[str]:
    out = []
    if m.get("diverged"):
        out.append("diverged")
    if m.get("constraint_violations"):
        out.append(f"{m['constraint_violations']} constraint violations")
    if m.get("solver_failures"):
        out.append(f"{m['solver_failures']} solver failures")
    return out


def ranking(controllers: dict, key: str) -> list[tuple[str, float | None]]:
    """``[(controller, criterion value)]`` best first."""
    def order(item):
        name, m = item
        v = value(m, key)
        return (bool(m.get("diverged")), v is None, np.inf if v is None else v)
    return [(n, value(m, key)) for n, m in sorted(controllers.items(), key=order)]


def sentence(scenario: str, controllers: dict, key: str) -> str:
    """One plain sentence: who wins this scenario, on what, by how much, with which flags."""
    ranked = ranking(controllers, key)
    crit = describe(key)
    best, v0 = ranked[0]
    if controllers[best].get("diverged") or v0 is None:
        return (f"{scenario}: no controller has a defined {crit} "
                f"({', '.join(n for n, _ in ranked)} — see the flags).")
    if len(ranked) == 1:
        s = f"{scenario}: only {best} flies this scenario; its {crit} is {shown(key, v0)}"
    else:
        nxt, v1 = ranked[1]
        if v1 is None:
            cmp = f"{nxt} (next) has none"
        elif v0 > 0:
            cmp = f"{shown(key, v1)} for {nxt} (next best, {v1 / v0:.2g}× larger)"
        else:
            cmp = f"{shown(key, v1)} for {nxt} (next best)"
        s = f"{scenario}: {best} wins on {crit}, {shown(key, v0)} against {cmp}"
    f = flags(controllers[best])
    s += f"; but it has {', '.join(f)}." if f else "; no constraint violation or solver failure."
    return s


def sentence_html(scenario: str, controllers: dict, key: str) -> str:
    """The sentence with the winner in bold and any flag in red."""
    s = html.escape(sentence(scenario, controllers, key))
    best = ranking(controllers, key)[0][0]
    s = s.replace(f" {html.escape(best)} ", f" <b>{html.escape(best)}</b> ", 1)
    if "; but it has" in s:
        head, tail = s.split("; but it has", 1)
        s = f"{head}; <span class='failtext'>but it has{tail}</span>"
    return f"<p class='verdict'>{s}</p>"
