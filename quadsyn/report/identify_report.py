"""The identification report: measured vs. simulated velocity, residuals, parameter table."""

from __future__ import annotations

import matplotlib.pyplot as plt

from ..models.velocity import AXES, PARAM_NAMES
from .html import figure_html, page, table_html, text

UNITS = {"u_l": "m/s", "u_m": "m/s", "u_n": "m/s", "omega": "rad/s"}


def _log_figure(log, sim, title):
    fig, axs = plt.subplots(4, 2, figsize=(12, 8), sharex=True,
                            gridspec_kw={"width_ratios": [3, 1.2]})
    for i, a in enumerate(AXES):
        ax = axs[i, 0]
        ax.step(log.t, log.mu_ref[:, i], where="post", color="0.7", lw=0.8, label="command")
        ax.plot(log.t, log.mu[:, i], "k", lw=1.0, label="measured")
        ax.plot(log.t, sim[:, i], "C3", lw=1.0, label="model (free run)")
        ax.set_ylabel(f"{a} [{UNITS[a]}]")
        r = log.mu[:, i] - sim[:, i]
        axs[i, 1].plot(log.t, r, "C0", lw=0.7)
        axs[i, 1].axhline(0, color="0.5", lw=0.5)
        axs[i, 1].set_ylabel("residual")
    axs[0, 0].legend(loc="upper right", fontsize=8, ncol=3)
    axs[-1, 0].set_xlabel("t [s]")
    axs[-1, 1].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def identify_report(result, metrics: dict, train, train_sims, val, val_sims, notes) -> str:
    """HTML for ``identify/report.html``."""
    m = result.model
    sections = []
    rows = []
    for i, n in enumerate(PARAM_NAMES):
        se = result.stderr.get(n)
        est = n in result.estimated
        rows.append([n, float(m.params[i]), se, (100 * se / abs(m.params[i])) if est and se
                     and m.params[i] else None, float(result.ls_params[i]) if est else None,
                     "estimated" if est else "not in model / not identifiable"])
    sections.append("<h2>Parameters (eq. 20)</h2>" + table_html(
        ["parameter", "value", "std. error (Newey–West)", "rel. [%]", "least squares", "status"],
        rows))
    sections.append(table_html(["axis", "delay [s]", "std. error"],
                               [[a, float(m.delay_s[i]), result.stderr_delay.get(a)]
                                for i, a in enumerate(AXES)]))
    for n in result.identifiability.get("notes", []):
        sections.append(text(n))
    for w in notes:
        sections.append(text("warning: " + w, "warn"))
    for part in ("train", "validation"):
        mm = metrics[part]
        sections.append(f"<h2>Free-run fit: {part}</h2>" + table_html(
            ["log", *[f"RMSE {a}" for a in AXES], *[f"fit % {a}" for a in AXES]],
            [["pooled", *mm["rmse"].values(), *mm["fit_percent"].values()]]
            + [[src, *v["rmse"].values(), *v["fit_percent"].values()]
               for src, v in mm["logs"].items()]))
    sections.append(text("Free run: the model is simulated from the recorded commands alone, from "
                         "the measured initial velocity; fit % = 100 (1 − ‖y − ŷ‖ / ‖y − ȳ‖)."))
    for logs, sims, part in ((train, train_sims, "training"), (val, val_sims, "validation")):
        for log, sim in zip(logs, sims):
            sections.append(figure_html(_log_figure(log, sim, f"{part}: {log.source}"),
                                        f"{part} {log.source}"))
    return page("quadsyn identify — velocity-input model", sections)
