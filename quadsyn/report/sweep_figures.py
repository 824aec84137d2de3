"""The sweep part of the validation report: per scenario, the distribution of every controller's
tracking errors over the seeded draws (table of p5 / p50 / p95 and box plots), the draws that
failed with their seeds, and the logged flight's own errors (``compare: flown``) beside them.
"""

from __future__ import annotations

import html

import matplotlib.pyplot as plt
import numpy as np

from ..evaluate.sweep_stats import calibration
from ..plotting import COMPACT_DPI, figure_html
from .html import table_html, text

SWEEP_METRICS = ("rmse", "steady_rmse", "max_abs_error", "steady_max_abs_error")
AXES = ("x", "y", "z", "psi")
TABLE_AXES = ("position", *AXES)
DEG = 180.0 / np.pi


def _scale(axis: str) -> float:
    return DEG if axis == "psi" else 1.0          # yaw in degrees, as the rest of the page


def sweep_table(entry: dict) -> str:
    """Rows controller x metric: p5 / p50 / p95 of position (the ranking's axis) and per axis,
    yaw in degrees; the flown row under each metric."""
    rows = []
    flown = entry.get("flown")
    for metric in SWEEP_METRICS:
        for name, m in entry["controllers"].items():
            s = m.get("sweep")
            if not s:
                continue
            cells = [f"{name} ({s['runs'] - s['failed']}/{s['runs']} draws)", metric]
            for a in TABLE_AXES:
                b = s[metric].get(a) or {}
                k = _scale(a)
                cells.append(None if b.get("p50") is None else
                             f"{k * b['p5']:.3g} / {k * b['p50']:.3g} / {k * b['p95']:.3g}")
            rows.append(cells)
        if flown:
            rows.append(["flown (the logged flight)", metric,
                         *[None if flown[metric].get(a) is None else
                           _scale(a) * flown[metric][a] for a in TABLE_AXES]])
    return table_html(["controller", "metric",
                       *[f"{a} p5 / p50 / p95 [{'deg' if a == 'psi' else 'm'}]"
                         for a in TABLE_AXES]], rows)


def verdict_sentence(name: str, cal: dict) -> str:
    """A plain sentence on how far to trust the prediction of controller ``name``."""
    outside = [(a, c) for a, c in cal["axes"].items() if not c["where"].startswith("inside")]
    n = len(cal["axes"])
    if not outside:
        return (f"{name}: the real flight falls inside the predicted p5–p95 band on all {n} "
                f"axes ({cal['draws']} draws).")
    parts = []
    for a, c in outside:
        r = c["flown_over_median"]
        if c["where"] == "above p95":
            parts.append(f"{r:.2g}× worse on {a} than predicted (median): unmodelled "
                         "error (a bias, a disturbance or a model error the draws lack)")
        else:
            parts.append(f"{1 / r:.2g}× better on {a} than predicted (median): the model's "
                         "disturbance or sensing is too large there")
    return (f"{name}: the real flight falls outside the predicted band on "
            f"{len(outside)} of {n} axes ({cal['draws']} draws) — the real flight was "
            + "; ".join(parts) + ".")


def flown_table(entry: dict) -> str:
    """Where the flown steady-window RMSE falls in each controller's sweep distribution, with
    the band's sharpness and a sentence per controller."""
    flown = entry.get("flown")
    if not flown:
        return ""
    rows, sentences = [], []
    for name, m in entry["controllers"].items():
        s = m.get("sweep")
        if not s:
            continue
        cal = calibration(flown, s)
        rows.append([name, cal["metric"], *[
            f"{c['flown']:.3g} in [{c['p5']:.3g}, {c['p95']:.3g}]: {c['where']}; p95/p5 "
            f"{c['sharpness']:.2f}" if (c := cal["axes"].get(a)) else "–" for a in AXES]])
        sentences.append(text(verdict_sentence(name, cal)))
    if not rows:
        return ""
    return ("<h3>The logged flight against the predicted distribution (steady-window RMSE)"
            "</h3>" + table_html(["controller", "band of", *AXES], rows) + "".join(sentences)
            + agreement_table(entry))


def agreement_table(entry: dict) -> str:
    """Whether each controller flies the logged law: its command on the logged states against
    the logged command (p99 |difference| and its share of the logged p99, per axis)."""
    agreement = entry.get("law_agreement") or {}
    if not agreement:
        return ""
    rows, sentences = [], []
    for name, a in agreement.items():
        rows.append([name, "yes" if a["agrees"] else "NO", *[
            f"{v['p99']:.3g} ({100 * v['p99_ratio']:.1f} %)" for v in a["axes"].values()]])
        if not a["agrees"]:
            sentences.append(text(
                f"{name} does not fly the law that was flown (worst axis {a['worst_axis']}: "
                f"{100 * a['worst_p99_ratio']:.0f} % of the logged command): its band predicts "
                "another controller than the one in the log."))
    axes = list(next(iter(agreement.values()))["axes"])
    rule = next(iter(agreement.values()))["rule"]
    return ("<h3>Does the replay fly the logged law?</h3>" + text(f"Rule: {rule}.")
            + table_html(["controller", "agrees", *[f"p99 |Δ{a}|" for a in axes]], rows)
            + "".join(sentences))


def replay_figures(entry: dict) -> list:
    """The flown error drawn over each controller's band of simulated error traces (p5-p95
    shaded, p50 dashed), and the flown error density over the band of the draws' densities
    (steady window); yaw in degrees. Empty without a flown trace or a band."""
    flown = entry.get("flown") or {}
    bands = {n: m["sweep"]["band"] for n, m in entry["controllers"].items()
             if (m.get("sweep") or {}).get("band")}
    if "trace" not in flown or not bands:
        return []
    unit = [1.0, 1.0, 1.0, float(np.rad2deg(1.0))]
    ylab = ["x error [m]", "y error [m]", "z error [m]", "yaw error [deg]"]
    figs = []
    fig, axs = plt.subplots(4, 1, figsize=(12, 9), sharex=True)
    ft = np.asarray(flown["trace"])
    for i, (name, b) in enumerate(bands.items()):
        tg = np.arange(len(b["trace"]["p50"])) * b["trace_step_s"]
        for j, ax in enumerate(axs):
            lo, mid, hi = (np.asarray(b["trace"][k])[:, j] * unit[j]
                           for k in ("p5", "p50", "p95"))
            ax.fill_between(tg, lo, hi, color=f"C{i}", alpha=0.2, lw=0,
                            label=f"{name}: p5–p95 of {b['draws']} draws")
            ax.plot(tg, mid, color=f"C{i}", ls="--", lw=0.8)
    tf = np.arange(ft.shape[0]) * bands[next(iter(bands))]["trace_step_s"]
    for j, ax in enumerate(axs):
        ax.plot(tf, ft[:, j] * unit[j], "k", lw=1.0, label="the logged flight")
        ax.set_ylabel(ylab[j])
        ax.axvline(entry.get("steady_after_s", 0.0), color="grey", lw=0.5)
    axs[0].legend(fontsize=7, ncol=3)
    axs[-1].set_xlabel("time [s]")
    fig.tight_layout()
    figs.append((fig, "error traces: the flight over the predicted band"))
    if "spectrum" in flown:
        fig, axs = plt.subplots(1, 4, figsize=(13, 3.2))
        fs = np.asarray(flown["spectrum"])
        for i, (name, b) in enumerate(bands.items()):
            f = np.asarray(b["frequency_hz"])
            for j, ax in enumerate(axs):
                lo, mid, hi = (np.asarray(b["spectrum"][k])[:, j] * unit[j] ** 2
                               for k in ("p5", "p50", "p95"))
                ax.fill_between(f, lo, hi, color=f"C{i}", alpha=0.2, lw=0, label=name)
                ax.plot(f, mid, color=f"C{i}", ls="--", lw=0.8)
        for j, ax in enumerate(axs):
            ax.loglog(f[:fs.shape[0]], fs[:, j] * unit[j] ** 2, "k", lw=1.0,
                      label="the logged flight")
            ax.set_title(AXES[j])
            ax.set_xlabel("frequency [Hz]")
        axs[0].set_ylabel("error density (steady window) [unit²/Hz]")
        axs[0].legend(fontsize=7)
        fig.tight_layout()
        figs.append((fig, "error spectra: the flight over the predicted band"))
    return figs


def box_plots(scenario: str, draws, entry: dict):
    """One row of box plots per metric (axes x, y, z, psi), a box per controller; the flown
    value as a horizontal line."""
    names = [n for n, m in entry["controllers"].items() if m.get("sweep")]
    if draws is None or not names:
        return None
    sub = draws[(draws["scenario"] == scenario) & draws["ok"]]
    fig, axs = plt.subplots(len(SWEEP_METRICS), 4, figsize=(13, 2.5 * len(SWEEP_METRICS)),
                            squeeze=False)
    flown = entry.get("flown")
    for i, metric in enumerate(SWEEP_METRICS):
        for j, a in enumerate(AXES):
            ax = axs[i, j]
            col = f"{metric}_{a}"
            data = [sub.loc[sub["controller"] == n, col].dropna().to_numpy()
                    if col in sub else np.zeros(0) for n in names]
            ax.boxplot([d if d.size else [np.nan] for d in data], whis=(5, 95))
            ax.set_xticks(range(1, len(names) + 1), names, fontsize=7)
            if flown:
                ax.axhline(flown[metric][a], color="k", ls="--", lw=1, label="flown")
            ax.set_title(f"{metric} {a}", fontsize=8)
            ax.tick_params(labelsize=7)
    if flown:
        axs[0, 0].legend(fontsize=7)
    fig.suptitle(f"{scenario}: distribution over the sweep's draws (whiskers p5–p95)")
    fig.tight_layout()
    return fig


def failed_draws(scenario: str, draws) -> str:
    if draws is None:
        return ""
    bad = draws[(draws["scenario"] == scenario) & ~draws["ok"]]
    if bad.empty:
        return ""
    rows = [[r.controller, r.draw, r.seed, r.error] for r in bad.itertuples()]
    body = table_html(["controller", "draw", "seed", "error"], rows)
    body = body.replace("<tr><td>", "<tr class='fail'><td>")      # every row is a failure
    n = int((draws["scenario"] == scenario).sum())
    return (f"<h3 class='failtext'>Failed draws: {len(bad)} of {n}</h3>" + body)


def failure_banner(metrics: dict) -> str:
    """One red sentence above the verdicts when any sweep draw failed (empty otherwise)."""
    failed = total = 0
    for entry in metrics["scenarios"].values():
        for m in entry["controllers"].values():
            s = m.get("sweep") or {}
            failed, total = failed + s.get("failed", 0), total + s.get("runs", 0)
    if not failed:
        return ""
    return text(f"{failed} of {total} sweep draws failed: the distributions below are over the "
                "draws that flew; each scenario's Failed draws table gives their seeds and "
                "errors (the command exits 3).", "failtext")


def sweep_section(scenario: str, entry: dict, draws=None) -> str:
    """The HTML of a scenario's sweep (empty without one): the table, the flown comparison,
    box plots from the draws table (``validate/draws.csv`` as a DataFrame) and failed draws."""
    has_sweep = any(m.get("sweep") for m in entry["controllers"].values())
    flown = entry.get("flown")
    if not has_sweep and not flown:
        return ""
    parts = [f"<h3>Monte Carlo sweep{' and the logged flight' if flown else ''}</h3>"]
    if flown and not has_sweep:
        parts.append(text("The logged flight's own errors over the same windows (no sweep)."))
        parts.append(table_html(["", "metric", *AXES],
                                [["flown", m, *[flown[m][a] for a in AXES]]
                                 for m in SWEEP_METRICS]))
        return "".join(parts)
    parts.append(text("Each cell: p5 / p50 / p95 over the seeded draws (see draws.csv)."))
    parts.append(sweep_table(entry))
    parts.append(flown_table(entry))
    for fig, what in replay_figures(entry):
        parts.append(figure_html(fig, f"{html.escape(scenario)} {what}", dpi=COMPACT_DPI,
                                 caption=False))
    fig = box_plots(scenario, draws, entry)
    if fig is not None:
        parts.append(figure_html(fig, f"{html.escape(scenario)} sweep", dpi=COMPACT_DPI,
                                 caption=False))
    parts.append(failed_draws(scenario, draws))
    return "".join(parts)
