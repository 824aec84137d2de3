"""The validation report: the paper's comparison figures, metrics and timing for every scenario.

Per scenario: the metrics table, step times, solver and constraint activity (diagnostics) and
the comparison figures of the NMPC-vs-baseline paper (paths, error norm, RMSE per axis, control
actions, step times). Then the figures each controller family contributes through its
``figures`` (the family contract of :mod:`quadsyn.controllers.base`), and every artifact's
certificate (:mod:`quadsyn.report.certificates`).
"""

from __future__ import annotations

import html

import matplotlib.pyplot as plt
import numpy as np

from ..controllers import REGISTRY
from .certificates import certificates_section
from .html import figure_html, page, table_html, text
from .metrics import AXES


def _paths(scen, runs):
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.6))
    first = next(iter(runs.values()))
    for ax, (i, j, lab) in zip(axs, ((0, 1, "x–y"), (0, 2, "x–z"))):
        ax.plot(first.ref[:, i], first.ref[:, j], "k--", lw=1.2, label="reference")
        for name, r in runs.items():
            ax.plot(r.pose[:, i], r.pose[:, j], lw=1.1, label=name)
        ax.set_xlabel(f"{AXES[i]} [m]")
        ax.set_ylabel(f"{AXES[j]} [m]")
        ax.set_title(f"{scen}: path in the {lab} plane")
        ax.axis("equal")
    axs[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def _error_norm(scen, runs):
    fig, ax = plt.subplots(figsize=(12, 3.6))
    for name, r in runs.items():
        ax.plot(r.t, np.linalg.norm(r.error, axis=1), lw=1.1, label=name)
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖η̃‖")
    ax.set_title(f"{scen}: tracking error norm")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _inputs(scen, runs):
    n_in = max(len(r.input_names) for r in runs.values())
    fig, axs = plt.subplots(n_in, 1, figsize=(12, 1.7 * n_in + 0.6), sharex=True)
    axs = np.atleast_1d(axs)
    for name, r in runs.items():
        for i, nm in enumerate(r.input_names):
            axs[i].step(r.control_t, r.control_u[:, i], where="post", lw=0.9, label=name)
            axs[i].set_ylabel(nm)
    axs[0].set_title(f"{scen}: control actions")
    axs[0].legend(fontsize=8, ncol=len(runs))
    axs[-1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def _rmse_bars(scen, metrics):
    names = list(metrics)
    fig, ax = plt.subplots(figsize=(8, 3.4))
    w = 0.8 / max(len(names), 1)
    for k, name in enumerate(names):
        vals = [metrics[name]["rmse"][a] for a in AXES]
        ax.bar(np.arange(4) + k * w, vals, w, label=name)
    ax.set_xticks(np.arange(4) + 0.4 - w / 2)
    ax.set_xticklabels(["x [m]", "y [m]", "z [m]", "ψ [rad]"])
    ax.set_ylabel("RMSE")
    ax.set_title(f"{scen}: RMSE per axis")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _step_times(scen, runs):
    fig, ax = plt.subplots(figsize=(12, 3.0))
    for name, r in runs.items():
        ax.plot(r.control_t, r.step_time_s * 1e3, lw=0.7, label=name)
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("controller step [ms]")
    ax.set_title(f"{scen}: controller step time over the run")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _metrics_table(metrics):
    rows = []
    for name, m in metrics.items():
        rows.append([name, *[m["rmse"][a] for a in AXES], m["rmse"]["position"],
                     *[m["steady_max_abs_error"][a] for a in AXES], m["settling_time_s"],
                     m["constraint_violations"], m["solver_failures"]])
    return table_html(["controller", "RMSE x", "RMSE y", "RMSE z", "RMSE ψ", "RMSE pos",
                       "steady max x", "steady max y", "steady max z", "steady max ψ",
                       "settling [s]", "constraint viol.", "solver fail."], rows)


def _timing_table(metrics):
    rows = [[name, m["step_time_ms"]["mean"], m["step_time_ms"]["median"],
             m["step_time_ms"]["p95"], m["step_time_ms"]["max"],
             m["diagnostics"].get("control_steps")] for name, m in metrics.items()]
    return table_html(["controller", "mean [ms]", "median [ms]", "p95 [ms]", "max [ms]",
                       "steps"], rows)


def _chattering_table(metrics):
    """Per controller and input: reversals of the command's step per second, and its total
    variation per second (``chattering`` of metrics.json)."""
    names = [n for m in metrics.values() for n in (m.get("chattering") or {}).get(
        "sign_changes_per_s", {})]
    names = list(dict.fromkeys(names))
    if not names:
        return ""
    rows = [[name, *[m["chattering"]["sign_changes_per_s"].get(n) for n in names],
             *[m["chattering"]["total_variation_per_s"].get(n) for n in names]]
            for name, m in metrics.items() if m.get("chattering")]
    return "<h3>Chattering of the commands (per second of the run)</h3>" + table_html(
        ["controller", *[f"reversals {n}" for n in names], *[f"variation {n}" for n in names]],
        rows)


def _diagnostics_table(metrics):
    keys = sorted({k for m in metrics.values() for k in m["diagnostics"]
                   if k.endswith("_steps") or k.startswith("iterations")})
    if not keys:
        return ""
    rows = [[name, *[m["diagnostics"].get(k) for k in keys]] for name, m in metrics.items()]
    return "<h3>Solver and constraint activity (control steps)</h3>" + table_html(
        ["controller", *keys], rows)


def family_figures(artifacts: dict, traces: dict) -> list[tuple[str, list]]:
    """``[(heading, [(title, Figure), ...])]`` from the ``figures`` of the artifacts' families.

    Families that share one figures function (the terminal-region pair, the motor families) are
    drawn once, together, with their artifacts and the traces of their controllers.
    """
    groups: dict = {}                       # figures function -> (family types, artifacts)
    for name, art in artifacts.items():
        fam = REGISTRY.get(art.get("type"))
        if fam is None or fam.figures is None:
            continue
        types, arts = groups.setdefault(fam.figures, ([], {}))
        if fam.type not in types:
            types.append(fam.type)
        arts[name] = art
    out = []
    for draw, (types, arts) in groups.items():
        figs = draw(arts, {k: df for k, df in traces.items() if k[1] in arts})
        if figs:
            out.append((", ".join(types), figs))
    return out


def validate_report(recipe, artifacts: dict, metrics: dict, runs: dict, draws=None) -> str:
    """HTML for ``validate/report.html`` (``draws``: the sweep's draws table, if any)."""
    from .sweep_figures import sweep_section
    sections = [text(f"Recipe {recipe.path} — closed-loop RK4 at dt = {recipe.validate.dt:g} s; "
                     "controllers sample at their own period with zero-order hold.")]
    for scen, entry in metrics["scenarios"].items():
        sr = {c: runs[(scen, c)] for c in entry["controllers"]}
        sections.append(f"<h2>Scenario {scen} (plant: {entry['plant']}, "
                        f"{entry['duration_s']:g} s, steady state from "
                        f"{entry['steady_after_s']:g} s)</h2>")
        sections.append(_metrics_table(entry["controllers"]))
        sections.append("<h3>Controller step time</h3>" + _timing_table(entry["controllers"]))
        sections.append(_diagnostics_table(entry["controllers"]))
        sections.append(_chattering_table(entry["controllers"]))
        sections.append(sweep_section(scen, entry, draws))
        for fig in (_paths(scen, sr), _error_norm(scen, sr), _rmse_bars(scen, entry["controllers"]),
                    _inputs(scen, sr), _step_times(scen, sr)):
            sections.append(figure_html(fig, scen))
    traces = {k: r.to_dataframe() for k, r in runs.items()}
    for heading, figs in family_figures(artifacts, traces):
        sections.append(f"<h2>Figures of {html.escape(heading)}</h2>")
        sections.extend(figure_html(f, t) for t, f in figs)
    sections.append(certificates_section(artifacts))
    return page(f"quadsyn validate — {recipe.name}", sections)
