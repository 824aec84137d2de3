"""The identification report: provenance, parameters by name, fit against baselines, residual
tests, disturbance model, and measured vs. simulated velocity per log."""

from __future__ import annotations

import html

import matplotlib.pyplot as plt
import numpy as np

from ..models.velocity import AXES, DIAGONAL, PARAM_NAMES
from ..plotting import COMPACT_DPI, figure_html
from .html import page, table_html, text

UNITS = {"u_l": "m/s", "u_m": "m/s", "u_n": "m/s", "omega": "rad/s"}
# the 18 parameters of eq. 20 by name and unit (mu_ref [m/s, rad/s] = M mu_dot + C mu)
PARAM_INFO = {
    "p1": ("M_l", "s"), "p2": ("M_l,omega (dx omega)", "s^3/rad^2"),
    "p3": ("M_m", "s"), "p4": ("M_m,omega (dy omega)", "s^3/rad^2"),
    "p5": ("M_n", "s"), "p6": ("M_omega,l (dx omega)", "s^2/m^2"),
    "p7": ("M_omega,m (dy omega)", "s^2/m^2"), "p8": ("M_omega", "s"),
    "p9": ("C_l", "1"), "p10": ("C_l,omega (dx omega)", "s^2/rad^2"),
    "p11": ("C_m", "1"), "p12": ("C_m,omega (dy omega)", "s^2/rad^2"),
    "p13": ("C_n", "1"), "p14": ("C_omega,l (dy omega^2)", "s/m^2"),
    "p15": ("C_omega,m (dx omega^2)", "s/m^2"), "p16": ("C_omega,x (dx^2 omega^2)", "s^2/m^2"),
    "p17": ("C_omega,y (dy^2 omega^2)", "s^2/m^2"), "p18": ("C_omega", "1"),
}
IN_STRUCTURE = {"diagonal": set(DIAGONAL), "second_order": set(DIAGONAL),
                "full": set(PARAM_NAMES)}


def _status(name: str, structure: str, estimated: bool) -> str:
    if estimated:
        return "estimated"
    if name not in IN_STRUCTURE.get(structure, set(PARAM_NAMES)):
        return "not in this structure"
    return "not identifiable from these data"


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


def _correlation_figure(corr: dict, title: str):
    fig, axs = plt.subplots(2, 4, figsize=(13, 5), sharex=True)
    for i, a in enumerate(AXES):
        c = corr[a]
        for row, key, label in ((0, "r_ee", "residual autocorrelation"),
                                (1, "r_ue", "command-residual cross-correlation")):
            ax = axs[row, i]
            ax.bar(c["lags"], c[key], color="C0", width=0.7)
            ax.axhspan(-c["band_95"], c["band_95"], color="C1", alpha=0.25, label="95 % band")
            ax.set_title(f"{a}: {label}", fontsize=8)
        axs[1, i].set_xlabel("lag [samples]")
    axs[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _spectrum_figure(model, logs, sims, dist: dict, sensing: dict | None):
    """Per axis: the free-run residual's one-sided density (pooled periodogram, log bands)
    against the model's: the input disturbance through the axis' lag plus the noise floor."""
    from ..identify import spectral as sp
    h = float(dist["sample_step_s"])
    fo = model.first_order()
    edges = sp.band_edges(1.0 / max(g.t[-1] - g.t[0] for g in logs), 0.5 / h)
    fig, axs = plt.subplots(1, 4, figsize=(13, 3.0))
    for j, (ax, a) in enumerate(zip(axs, AXES)):
        res = [sp.uniform(g.t, (g.mu - s)[:, [j]], h)[:, 0] for g, s in zip(logs, sims)]
        f, G = sp.residual_density(res, h, edges)
        m, c = fo.M_diagonal[j], fo.C_diagonal[j]
        d = dist["axes"][a]
        through = sp.density_at(d["frequency_hz"], d["density"], f) / sp.inv_G2_at(f, m, c)
        noise = 2 * h * (sensing["velocity_std"][a] if sensing else 0.0) ** 2
        ax.loglog(f, G, "k.", label="residual (training logs)")
        ax.loglog(f, through, "C0-", label="input disturbance through the lag")
        ax.loglog(f, np.full_like(f, noise), "C1--", label="velocity noise floor")
        ax.loglog(f, through + noise, "C3-", lw=0.8, label="model total")
        ax.set_title(a)
        ax.set_xlabel("frequency [Hz]")
    axs[0].set_ylabel("one-sided density [unit²/Hz]")
    axs[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _test(t: dict | None) -> str:
    if not t:
        return "–"
    return f"{'passed' if t['passed'] else 'failed'} (p = {t['p']:.2g})"


def _versus(row: dict, key: str) -> str:
    b = row.get(key)
    if not b:
        return "–"
    return (f"{'better' if b['model_wins'] else 'WORSE'}: {b['model_rmse']:.3g} vs "
            f"{b['rmse']:.3g}")


def adequacy_section(adequacy: dict) -> str:
    """"Is the model good enough?": one line per axis and each flag as a sentence
    (:mod:`quadsyn.identify.adequacy`); an axis with a flag is marked."""
    rows, flags = [], []
    for a, r in adequacy.items():
        ex = r["excitation"]
        lo, hi = ex["identified"]
        asked = [d for d in ex["demand"].values()]
        demand = (f"{min(d[0] for d in asked):.3g} to {max(d[1] for d in asked):.3g}"
                  if asked else "–")
        verdict = "adequate" if not r["flags"] else f"{len(r['flags'])} flag(s)"
        rows.append((not r["flags"], [a, _test(r.get("whiteness")),
                                      _test(r.get("independence")), _versus(r, "arx22"),
                                      _versus(r, "command"), f"{lo:.3g} to {hi:.3g}", demand,
                                      verdict]))
        flags += [f"{a}: {f}" for f in r["flags"]]
    head = ["axis", "residual white (Ljung–Box)", "residual independent of the command",
            "model vs ARX(2, 2), validation RMSE", "model vs response = command",
            "identified range (command, velocity)", "scenarios ask for", "verdict"]
    body = "".join(f"<tr{'' if ok else ' class=notmet'}>"
                   + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>"
                   for ok, cells in rows)
    table = ("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"
             + body + "</table>")
    why = text("Tests on the validation logs' free-run residual at the 5 % level; the "
               "independence test prewhitens command and residual by the command's AR(10) "
               "filter. A residual that is not white is common in flight (wind, the vehicle's "
               "own loops: the disturbance model carries its colour); one correlated with the "
               "command, a loss to a baseline, or a scenario beyond the identified range is a "
               "reason to distrust the model there. Ranges: 0.5–99.5 % of the training logs; "
               "the scenarios' body-frame velocity of their reference.")
    return ("<h2>Is the model good enough?</h2>" + table
            + "".join(text("flag: " + f, "warn") for f in flags) + why)


def _window(log) -> str:
    return f"t = {log.t[0]:.1f}–{log.t[-1]:.1f} s"


def identify_report(result, metrics: dict, train, train_sims, val, val_sims, notes,
                    header: dict | None = None, model_doc: dict | None = None) -> str:
    """HTML for ``identify/report.html``."""
    m = result.model
    structure = m.structure
    model_doc = model_doc or {}
    sections = []
    if header:
        sections.append(table_html(["", ""], [
            ["recipe", f"{header['recipe']} ({header['recipe_path']})"],
            ["recipe sha256", header.get("recipe_sha256")],
            ["quadsyn", f"{header['quadsyn']}, commit {header.get('git_commit') or 'unknown'}"],
            ["date", header["date"]],
            *[[f"log {i + 1}", f"{s['path']}  sha256 {s['sha256']}"]
              for i, s in enumerate(header["sources"])]]))
    if metrics.get("adequacy"):
        sections.append(adequacy_section(metrics["adequacy"]))
    sections.append(text(f"structure: {structure}"
                         + (" (J2 mu_ddot + M mu_dot + C mu = mu_ref(t − tau) per axis, eq. S1)"
                            if m.is_second_order else " (eq. 20)")))
    rows = []
    for i, n in enumerate(PARAM_NAMES):
        se = result.stderr.get(n)
        est = n in result.estimated
        name, unit = PARAM_INFO[n]
        rows.append([name, n, unit, float(m.params[i]), se,
                     (100 * se / abs(m.params[i])) if est and se and m.params[i] else None,
                     float(result.ls_params[i]) if est else None, _status(n, structure, est)])
    if m.is_second_order:
        se2 = result.identifiability.get("stderr_J2", {})
        for i, a in enumerate(AXES):
            rows.append([f"J2_{a}", "J2", "s^2", float(m.j2[i]), se2.get(a), None, None,
                         "estimated"])
    sections.append("<h2>Parameters</h2>" + table_html(
        ["parameter", "key", "unit", "value", "std. error (Newey–West)", "rel. [%]",
         "least squares", "status"], rows))
    ds = model_doc.get("delay_search", {})
    sections.append("<h2>Input delays</h2>" + text(
        f"search: {ds.get('mode', '?')}, bounds [{ds.get('min_s', 0):g}, "
        f"{ds.get('max_s', float('nan')):g}] s, grid step {ds.get('grid_step_s', 0):g} s, "
        "refined continuously within the bounds") + table_html(
        ["axis", "delay [s]", "std. error"],
        [[a, float(m.delay_s[i]), result.stderr_delay.get(a)] for i, a in enumerate(AXES)]))
    if m.is_second_order:
        red = model_doc.get("first_order_reduction", {})
        sections.append(text("first-order reduction (first_order.yaml; for controllers built "
                             f"on the paper's form): {red.get('method', '')}; delays "
                             + ", ".join(f"{a} {v:.3f} s" for a, v in
                                         red.get("delay_s", {}).items())))
    for n in result.identifiability.get("notes", []):
        sections.append(text(n))
    ident = result.identifiability
    if metrics.get("closed_loop") or ident.get("estimator") == "instrumental":
        sections.append("<h2>Closed-loop data</h2>")
        for f in metrics.get("closed_loop", []):
            sections.append(text("warning: " + f["message"], "warn"))
        if ident.get("estimator") == "instrumental":
            r2 = ident.get("first_stage_r2", {})
            ls_axes = ident.get("least_squares_axes", [])
            sections.append(text(
                "estimator: instrumental (the desired trajectory as the instrument; first-stage "
                "R^2 of the command on the reference: "
                + ", ".join(f"{a} {v:.2f}" for a, v in r2.items()) + ")"
                + (f"; without an instrument, least squares kept for {', '.join(ls_axes)}"
                   if ls_axes else "")))
        else:
            sections.append(text("estimator: least squares (identify.estimator: instrumental "
                                 "uses the desired trajectory as an instrument)"))
    for w in notes:
        sections.append(text("warning: " + w, "warn"))
    base = metrics.get("baselines", {})
    for part in ("train", "validation"):
        mm = metrics[part]
        rows = [["model (pooled)", *mm["rmse"].values(), float(np.mean(list(mm["rmse"].values())))]]
        for key, label in (("arx22", "ARX(2, 2)"), ("command", "response = command")):
            if part in base.get(key, {}):
                r = base[key][part]["rmse"]
                rows.append([label, *r.values(), float(np.mean(list(r.values())))])
        sections.append(f"<h2>Free-run RMSE: {part}</h2>" + table_html(
            ["", *[f"RMSE {a}" for a in AXES], "mean"], rows))
        sections.append(table_html(
            ["log", *[f"RMSE {a}" for a in AXES], *[f"fit % {a}" for a in AXES]],
            [["pooled", *mm["rmse"].values(), *mm["fit_percent"].values()]]
            + [[src, *v["rmse"].values(), *v["fit_percent"].values()]
               for src, v in mm["logs"].items()]))
    sections.append(text("Free run: the model is simulated from the recorded commands alone, from "
                         "the measured initial velocity; fit % = 100 (1 − ‖y − ŷ‖ / ‖y − ȳ‖). "
                         "ARX(2, 2): least squares on the one-step equation error, then free "
                         "run on the sample index."))
    dist = model_doc.get("disturbance")
    if dist and all("density" in v for v in dist["axes"].values()):
        sections.append("<h2>Input disturbance model</h2>" + text(dist["method"])
                        + figure_html(_spectrum_figure(result.model, train, train_sims, dist,
                                                       model_doc.get("sensing")),
                                      "residual spectra and the fitted components",
                                      dpi=COMPACT_DPI, caption=False)
                        + table_html(["axis", "flight-to-flight log-std of the power"],
                                     [[a, v["flight_log_std"]]
                                      for a, v in dist["axes"].items()]))
    elif dist:
        sections.append("<h2>Input disturbance model</h2>" + text(dist["method"]) + table_html(
            ["axis", "sigma", "correlation time [s]", "white fraction of the equation error"],
            [[a, v["sigma"], v.get("tau_c_s"), v.get("white_fraction")]
             for a, v in dist["axes"].items()]))
    sens = model_doc.get("sensing")
    if sens:
        sections.append("<h2>Sensing model</h2>" + text(sens["method"]) + table_html(
            ["axis", "white std", "drift rate: sigma @ correlation time [s]",
             "flight-to-flight log-std", "velocity lag per log [s]"],
            [[a, v["white_std"], "; ".join(f"{c['sigma']:.3g} @ {c['tau_c_s']:.3g}"
                                           for c in v["drift_rate"]),
              v.get("flight_log_std"), ", ".join(f"{x:.3f}" for x in v["velocity_lag_s"])]
             for a, v in sens["position"].items()])
            + table_html(["axis", "velocity noise std"],
                         [[a, v] for a, v in sens["velocity_std"].items()]))
    res = metrics.get("residuals", {})
    sections.append("<h2>Residual tests</h2>")
    for part, logs in (("train", train), ("validation", val)):
        if part in res and logs:
            names = ", ".join(f"{g.name} ({_window(g)})" for g in logs)
            sections.append(figure_html(_correlation_figure(res[part], f"{part}: {names}"),
                                        f"residual correlations {part}", dpi=COMPACT_DPI,
                                        caption=False))
    for logs, sims, part in ((train, train_sims, "training"), (val, val_sims, "validation")):
        for log, sim in zip(logs, sims):
            title = f"{part}: {log.name}, {_window(log)}"
            sections.append(f"<h3>{html.escape(title)}</h3>"
                            + figure_html(_log_figure(log, sim, title), title,
                                          dpi=COMPACT_DPI, caption=False))
    return page("quadsyn identify — velocity-input model", sections, kind="identify")
