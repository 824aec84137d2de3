"""The validation report: a verdict first, then the evidence per scenario, built from artifacts.

The page is drawn from ``metrics.json`` (which carries the provenance, each scenario's ranking
criterion and any published values), the traces (one DataFrame per scenario x controller, the
columns of ``traces/*.csv``) and the synthesized artifacts, so ``quadsyn report`` rebuilds the
very page the validate stage wrote. Order: provenance and links; a table of contents; the
verdict (per scenario: controllers ranked by the stated criterion, transient and steady-state
figures apart, violations and failures in red, one sentence); per scenario the published
values beside quadsyn's, steady-state, transient, timing and solver tables and the figures;
the figures each controller family contributes (:attr:`Family.figures`, each shared artifact
once); every certificate (:mod:`quadsyn.report.certificates`).
"""

from __future__ import annotations

import html
import re

from .. import plotting
from ..controllers import REGISTRY
from ..evaluate.metrics import AXES, TOL, stated_constraints
from ..evaluate.windows import SETTLE_FLOOR, SETTLE_FRACTION, STEADY_SEGMENT_FRACTION
from . import validate_figures as vf
from . import verdict
from .caveats import caveats
from .certificates import certificates_section
from .html import fmt, page, table_html, text
from .summary import summary_sentences, sweep_sentence


def anchor(name: str) -> str:
    return "s-" + re.sub(r"[^a-zA-Z0-9_-]", "-", name)


def _deg(axis: str, v):
    import math
    return None if v is None else (math.degrees(v) if axis == "psi" else v)


def _axes_row(block: dict | None) -> list:
    block = block or {}
    return [_deg(a, block.get(a)) for a in (*AXES, "position")]


AXIS_HEAD = ["x [m]", "y [m]", "z [m]", "ψ [deg]", "position [m]"]


def _flag_cell(n) -> str:
    return f"<td class='bad'>{n}</td>" if n else f"<td>{fmt(n)}</td>"


def _ms(v):
    return None if v is None else 1e3 * v


def settling_text(m: dict) -> str:
    """A run's settling time as words: 0 s is a run that started inside the band and stayed,
    "never" one outside it at the end (said so for a run that started inside it)."""
    ts = m.get("settling_time_s")
    if ts == 0.0:
        return "0 s (started inside the band)"
    if ts is not None:
        return fmt(ts)
    segs = (m.get("windows") or {}).get("segments") or [{}]
    if segs[0].get("change") is not None and segs[0]["change"] <= 1e-9 and len(segs) == 1:
        return "never (left the band it started in)"
    return "never"


def verdict_table(controllers: dict, key: str) -> str:
    """Ranked controllers: criterion, steady state, transient, period, flags (red when > 0)."""
    head = ["rank", "controller", f"{verdict.describe(key)}", "steady RMSE pos. [m]",
            "steady max pos. [m]", "transient RMSE pos. [m]", "transient max pos. [m]",
            "settling [s]", "period asked / run [ms]", "constraint violations",
            "solver failures", "diverged"]
    rows = []
    for k, (name, v) in enumerate(verdict.ranking(controllers, key), 1):
        m = controllers[name]
        w = m.get("windows") or {}
        p = m.get("control_period_s") or {}
        per = f"{fmt(_ms(p.get('requested')))} / {fmt(_ms(p.get('actual')))}"
        cells = [str(k), f"<b>{html.escape(name)}</b>" if k == 1 else html.escape(name),
                 html.escape(verdict.shown(key, v)),
                 fmt((w.get("steady_rmse") or {}).get("position")),
                 fmt((m.get("steady_max_abs_error") or {}).get("position")),
                 fmt((w.get("transient_rmse") or {}).get("position")),
                 fmt((w.get("transient_max_abs_error") or {}).get("position")),
                 html.escape(settling_text(m)), per]
        tds = "".join(f"<td>{c}</td>" for c in cells)
        tds += _flag_cell(m.get("constraint_violations")) + _flag_cell(m.get("solver_failures"))
        tds += "<td class='bad'>yes</td>" if m.get("diverged") else "<td>no</td>"
        cls = " class='fail'" if verdict.flags(m) else ""
        rows.append(f"<tr{cls}>{tds}</tr>")
    header = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    return (f"<div class='wide'><table class='verdict'><tr>{header}</tr>{''.join(rows)}"
            "</table></div>")


def definitions(metrics: dict) -> str:
    keys = sorted({e.get("rank_by", "steady_rmse.position")
                   for e in metrics["scenarios"].values()})
    crit = "; ".join(f"{verdict.describe(k)} ({k})" for k in keys)
    return "<div class='defs'>" + "".join(text(s) for s in (
        f"Ranking criterion: {crit}; lower is better; a run that diverged ranks last. "
        "A recipe sets it with validate.rank_by or per scenario with rank_by.",
        "Windows come from the reference: a moving reference is one segment, its steady window "
        "from the scenario's steady_after_s to the end; a set-point reference is cut at each "
        f"change, and each segment's first {STEADY_SEGMENT_FRACTION:.3g} is its transient, the "
        "rest its steady window — a later set-point change never counts as steady-state error.",
        f"Settling time: from the start of each segment, the time after which the position "
        f"error norm (the yaw error in a yaw-only scenario) stays below "
        f"{SETTLE_FRACTION:.0%} of the reference change that opens the segment (for the "
        f"first segment the initial error), and never below {SETTLE_FLOOR[0] * 1e3:g} mm "
        f"({SETTLE_FLOOR[1] * 1e3:g} mrad); the table shows the longest over the segments, "
        "“never” if the error is outside the band at the end.",
        f"A constraint violation is a control step at which a bound the controller states "
        f"(Family.constraints) or the plant's own is exceeded by more than {TOL:g}; a solver "
        "failure is a step whose diagnostics status is a failure.",
        "Angles are in degrees and angular rates in deg/s on this page; metrics.json keeps SI "
        "units (radians). RMSE and errors are reference minus actual on the integration grid.",
    )) + "</div>"


def provenance_html(prov: dict, date: str | None) -> str:
    rows = [["recipe", f"{prov.get('recipe')} ({prov.get('recipe_path')})"],
            ["recipe sha256", prov.get("recipe_sha256")],
            ["quadsyn", f"{prov.get('quadsyn')}, commit {prov.get('git_commit') or 'unknown'}"]]
    if date:
        rows.append(["date", date])
    rows += [["model", f"{m['path']}  sha256 {m['sha256']}"] for m in prov.get("models", [])]
    rows += [[f"log {i + 1}", f"{s['path']}  sha256 {s['sha256']}"]
             for i, s in enumerate(prov.get("logs", []))]
    links = ("<p class='note'>Artifacts: <a href='metrics.json'>metrics.json</a> · "
             "<a href='traces/'>traces/</a> (one CSV per scenario × controller) · "
             "<a href='../manifest.json'>manifest.json</a> (written by quadsyn run) · "
             "<a href='../synthesize/'>synthesize/</a> (the controllers)</p>")
    return "<div class='prov'>" + table_html(["provenance", ""], rows) + links + "</div>"


def toc(items: list[tuple[str, str]]) -> str:
    lis = "".join(f"<li><a href='#{a}'>{html.escape(t)}</a></li>" for a, t in items)
    return f"<nav class='toc'><b>Contents</b><ol>{lis}</ol></nav>"


def published_table(entry: dict) -> str:
    pub = entry.get("published")
    if not pub:
        return ""
    rows = []
    for ctrl, vals in pub["upper_bounds"].items():
        m = entry["controllers"].get(ctrl)
        for key, bound in vals.items():
            v = verdict.value(m, key) if m else None
            ok = None if v is None else v <= bound
            cls = "" if ok is None or ok else " class='fail'"
            rows.append(f"<tr{cls}><td>{html.escape(ctrl)}</td>"
                        f"<td>{html.escape(verdict.describe(key))}</td>"
                        f"<td>&lt; {html.escape(verdict.shown(key, bound))}</td>"
                        f"<td>{html.escape(verdict.shown(key, v))}</td>"
                        f"<td>{'within' if ok else ('outside' if ok is False else '–')}</td></tr>")
    head = "".join(f"<th>{h}</th>" for h in ("controller", "metric", "paper (published)",
                                             "quadsyn", "quadsyn within the paper's bound"))
    return ("<h3>The paper's published values beside quadsyn's</h3>"
            + text(f"Source: {pub['source']}. Only values the repository documents are shown.")
            + f"<table><tr>{head}</tr>{''.join(rows)}</table>")


def _readable(key: str) -> str:
    if key.startswith("status_") and key.endswith("_steps"):
        return f"status {key[7:-6]} [steps]"
    if key.endswith("_steps"):
        return f"{key[:-6].replace('_', ' ')} [steps]"
    return key.replace("_", " ")


def _transposed(title: str, controllers: dict, keys: list, get, readable=_readable) -> str:
    """A table with one column per controller, folded (``<details>``) when it is long."""
    if not keys:
        return ""
    names = list(controllers)
    rows = [[readable(k), *[get(controllers[n], k) for n in names]] for k in keys]
    table = "<div class='wide'>" + table_html(["", *names], rows) + "</div>"
    if len(keys) <= 8:
        return f"<h3>{html.escape(title)}</h3>" + table
    return (f"<details><summary><b>{html.escape(title)}</b> ({len(keys)} rows; click to "
            f"open)</summary>{table}</details>")


def scenario_tables(entry: dict) -> str:
    cs = entry["controllers"]
    win = lambda m, k: (m.get("windows") or {}).get(k)
    steady = table_html(["controller", *[f"RMSE {h}" for h in AXIS_HEAD],
                         *[f"max {h}" for h in AXIS_HEAD]],
                        [[n, *_axes_row(win(m, "steady_rmse")),
                          *_axes_row(m.get("steady_max_abs_error"))] for n, m in cs.items()])
    trans = table_html(["controller", *[f"RMSE {h}" for h in AXIS_HEAD[:4]], "max pos. [m]",
                        "settling [s]", "whole-run RMSE pos. [m]"],
                       [[n, *_axes_row(win(m, "transient_rmse"))[:4],
                         (win(m, "transient_max_abs_error") or {}).get("position"),
                         settling_text(m),
                         m["rmse"]["position"]]
                        for n, m in cs.items()])
    seg_rows = []
    for n, m in cs.items():
        for k, s in enumerate((m.get("windows") or {}).get("segments", [])):
            seg_rows.append([n, k + 1, s["t_start"], s["steady_from_s"], s["t_end"],
                             s["change"], s["settling_time_s"], s.get("overshoot")])
    segs = ""
    if any(len((m.get("windows") or {}).get("segments", [])) > 1 for m in cs.values()):
        segs = "<h4>Per set-point segment</h4>" + table_html(
            ["controller", "segment", "from [s]", "steady from [s]", "to [s]",
             "change [m]", "settling [s]", "overshoot [m]"], seg_rows)
    timing = table_html(["controller", "mean [ms]", "median [ms]", "p95 [ms]", "max [ms]",
                         "control steps", "period asked [ms]", "period run [ms]"],
                        [[n, m["step_time_ms"]["mean"], m["step_time_ms"]["median"],
                          m["step_time_ms"]["p95"], m["step_time_ms"]["max"],
                          m["diagnostics"].get("control_steps"),
                          _ms((m.get("control_period_s") or {}).get("requested")),
                          _ms((m.get("control_period_s") or {}).get("actual"))]
                         for n, m in cs.items()])
    dkeys = sorted({k for m in cs.values() for k in m["diagnostics"]
                    if k != "control_steps" and (k.endswith("_steps") or k.startswith(
                        ("iterations", "solve_time")))})
    diag = _transposed("Solver and constraint activity", cs, dkeys,
                       lambda m, k: m["diagnostics"].get(k))
    chat_keys = list(dict.fromkeys(i for m in cs.values() for i in (
        (m.get("chattering") or {}).get("sign_changes_per_s") or {})))
    chat = _transposed(
        "Chattering of the commands: reversals of the command's step per second and its total "
        "variation per second", cs,
        [f"reversals {i}" for i in chat_keys] + [f"variation {i}" for i in chat_keys],
        lambda m, k: ((m.get("chattering") or {}).get(
            "sign_changes_per_s" if k.startswith("reversals") else "total_variation_per_s")
            or {}).get(k.split(" ", 1)[1]), readable=str)     # input names as the plant has them
    return ("<h3>Steady state (the steady windows)</h3>" + steady
            + "<h3>Transient (the transient windows)</h3>" + trans + segs
            + "<h3>Controller step time (wall clock on this machine)</h3>" + timing
            + diag + chat)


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


def scenario_figures(entry: dict, traces: dict, constraints: dict) -> list:
    cs = entry["controllers"]
    first = next(iter(traces.values()))
    in_names = [c for c in first.columns if c in _input_columns(traces)]
    # in pairs, side by side: errors | commands, path | step times, rates | bounded states
    figs = [("tracking error per axis", vf.tracking_errors(traces, cs)),
            ("commands with their bounds", vf.inputs(traces, in_names, constraints)),
            ("path", vf.paths(traces)),
            ("step time distribution", vf.solve_time_cdf(cs)),
            ("change of the commands per step", vf.input_rates(traces, in_names,
                                                               constraints, cs)),
            ("bounded states", vf.bounded_states(traces, constraints))]
    return [(t, f) for t, f in figs if f is not None]


INPUT_COLUMNS = {"u_l_ref", "u_m_ref", "u_n_ref", "omega_ref", "T", "phi", "theta",
                 "u1", "u2", "u3", "u4"}


def _input_columns(traces: dict) -> set:
    return INPUT_COLUMNS & set(next(iter(traces.values())).columns)


IMPLEMENTATIONS = {"python": "the Python controller step",
                   "c": "the exported C step (quadsyn export, compiled and called through "
                        "ctypes: software in the loop)"}


def implementation_line(entry: dict) -> str:
    """The paragraph saying which implementation of each controller flew ('' for metrics that
    do not record it)."""
    by: dict = {}
    for name, m in entry["controllers"].items():
        if "implementation" in m:
            by.setdefault(m["implementation"], []).append(name)
    if not by:
        return ""
    parts = [f"{IMPLEMENTATIONS.get(k, k)} ({', '.join(v)})" for k, v in sorted(by.items())]
    return text("Flown: " + "; ".join(parts) + ".")


@plotting.style()               # the figures drawn and saved on the page take the look
def validate_report(metrics: dict, artifacts: dict, traces: dict, date: str | None = None,
                    draws=None) -> str:
    """HTML for ``validate/report.html`` from metrics.json, the artifacts and the traces.

    ``traces`` maps (scenario, controller) to the trace DataFrame; ``date`` is the only
    wall-clock value of the page besides the timing tables; ``draws``: the sweep's draws table
    (draws.csv), if any.
    """
    from .sweep_figures import failure_banner, sweep_section
    prov = metrics.get("provenance", {})
    plotting.use([c for e in metrics["scenarios"].values() for c in e["controllers"]])
    constraints = {n: stated_constraints(a) for n, a in artifacts.items()}
    items = [("verdict", "Verdict")]
    verdicts, bodies = [], []
    # only the design model, and no logged flight to hold the prediction against
    design_only = all(e.get("plant") == "model" and not e.get("flown")
                      for e in metrics["scenarios"].values())
    for scen, entry in metrics["scenarios"].items():
        key = entry.get("rank_by", "steady_rmse.position")
        cs = entry["controllers"]
        flags = caveats(entry, key, constraints, design_only)
        swept = sweep_sentence(scen, entry)
        verdicts.append(verdict.sentence_html(scen, cs, key)
                        + (text(swept, "verdict") if swept else "")
                        + "".join(text("flag: " + f, "warn") for f in flags)
                        + verdict_table(cs, key))
        a = anchor(scen)
        items.append((a, f"Scenario {scen}"))
        sr = {c: traces[(scen, c)] for c in cs}
        body = [f"<h2 id='{a}'>Scenario {html.escape(scen)}</h2>",
                text(f"plant {entry['plant']}, {entry['duration_s']:g} s, steady state from "
                     f"{entry['steady_after_s']:g} s"
                     + (" (a third of the duration: the default; set steady_after_s to change "
                        "it)" if abs(entry['steady_after_s'] - entry['duration_s'] / 3) < 1e-9
                        else "")
                     + f" for single-segment references; ranked by {verdict.describe(key)}."),
                implementation_line(entry), published_table(entry), scenario_tables(entry),
                sweep_section(scen, entry, draws)]
        body.append("<div class='grid'>" + "".join(
            plotting.figure_html(fig, f"{scen}: {title}")
            for title, fig in scenario_figures(entry, sr, constraints)) + "</div>")
        bodies.append("".join(body))
    fam = family_figures(artifacts, traces)
    if fam:
        items.append(("family-figures", "Figures of the controller families"))
    items.append(("certificates", "Certificates"))
    dt = prov.get("dt")
    sections = [provenance_html(prov, date),
                text("Closed-loop RK4 at dt = " + (f"{dt:g} s" if dt else "the recipe's dt")
                     + "; every controller is sampled at its own period exactly (an integration "
                     "step is split at a control instant), with zero-order hold. The period "
                     "each controller asks for and the one its run shows are in the verdict."),
                toc(items), "<h2 id='verdict'>Verdict</h2>", failure_banner(metrics),
                *[text(x, "verdict") for x in summary_sentences(metrics)],
                definitions(metrics), *verdicts,
                *bodies]
    if fam:
        sections.append("<h2 id='family-figures'>Figures of the controller families</h2>")
        for heading, figs in fam:
            sections.append(f"<h3>{html.escape(heading)}</h3>")
            sections.extend(plotting.figure_html(f, t) for t, f in figs)
    sections.append(certificates_section(artifacts))
    return page(f"quadsyn validate — {prov.get('recipe', '')}", sections, kind="validate")
