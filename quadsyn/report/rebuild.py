"""``quadsyn report``: validation pages rebuilt from artifacts, and runs compared side by side.

A run folder is ``runs/<recipe name>/`` (holding ``validate/``) or a ``validate/`` folder itself.
Its page is drawn again from ``metrics.json``, ``traces/*.csv`` and the synthesized artifacts in
the sibling ``synthesize/`` (without them the page has no bounds, family figures or
certificates), exactly as the validate stage draws it. Several runs give one more page: per
scenario, each controller's ranking criterion and flags in every run, side by side.

A page is written only where quadsyn may: ``report.html`` of a validate folder quadsyn stamped
(the page listed in the stamp, or carrying quadsyn's marker), and a side-by-side page that is
new or was written by ``quadsyn report`` before (its ``<head>`` carries the compare marker,
:func:`quadsyn.report.html.marker`); any other existing file is refused, never replaced. Each
write holds the writer lock of the folder it writes into.
"""

from __future__ import annotations

import html
import json
import os
import tempfile
from pathlib import Path

import pandas as pd

from ..artifacts import STAMP, _stamped_files, writer_lock
from ..controllers.artifact import read_controller
from ..errors import OutputError, RecipeError
from . import verdict
from .html import page, page_kind, text


def validate_folder(run_dir: Path) -> Path:
    """The ``validate/`` folder of a run folder (or the folder itself)."""
    run_dir = Path(run_dir)
    for cand in (run_dir / "validate", run_dir):
        if (cand / "metrics.json").is_file():
            return cand
    raise RecipeError(f"{run_dir}: is not a run folder (no validate/metrics.json and no "
                      "metrics.json in it)")


def load_run(run_dir: Path) -> tuple[Path, dict, dict, dict]:
    """``(validate folder, metrics, artifacts, traces)`` of a run folder."""
    folder = validate_folder(run_dir)
    try:
        metrics = json.loads((folder / "metrics.json").read_text())
    except ValueError as exc:
        raise RecipeError(f"{folder / 'metrics.json'}: is not valid JSON ({exc})") from None
    from ..evaluate.metrics_file import check_metrics, trace_path
    check_metrics(metrics, str(folder / "metrics.json"))
    synth = folder.parent / "synthesize"
    artifacts, traces = {}, {}
    pairs = [(s, c) for s, entry in metrics["scenarios"].items() for c in entry["controllers"]]
    flat = [f"{s}__{c}" for s, c in pairs]
    for scen, ctrl in pairs:
        csv = trace_path(folder, scen, ctrl)
        if not csv.is_file() and len(set(flat)) == len(flat):
            # the flat layout of a run validated before traces/<scenario>/ (its names must map
            # one-to-one to files: `s` x `x__kin` and `s__x` x `kin` once shared one)
            legacy = folder / "traces" / f"{scen}__{ctrl}.csv"
            csv = legacy if legacy.is_file() else csv
        if not csv.is_file():
            raise RecipeError(f"{csv}: is missing (the trace of {scen} × {ctrl})")
        traces[(scen, ctrl)] = pd.read_csv(csv)
    for ctrl in dict.fromkeys(c for _, c in pairs):
        art = synth / f"{ctrl}.yaml"
        if art.is_file():
            artifacts[ctrl] = read_controller(art)
    return folder, metrics, dict(sorted(artifacts.items())), traces   # the stage's order


def _head(path: Path) -> str:
    with open(path, "rb") as fh:
        return fh.read(4096).decode("utf-8", errors="replace")


def _may_replace(path: Path, kind: str, listed: bool = False) -> None:
    """Refuse to write ``path`` unless it is new or a ``kind`` page quadsyn wrote (``listed``:
    the stamp of its folder names it)."""
    try:
        if not path.exists() and not path.is_symlink():
            return
        if path.is_symlink() or not path.is_file():
            raise OutputError(f"{path}: exists and is not a regular file; quadsyn never replaces "
                              "it: choose another --out")
        if listed or page_kind(_head(path)) == kind:
            return
    except OSError as exc:
        raise OutputError(f"{path}: cannot read it to check it is quadsyn's page "
                          f"({exc.strerror}); choose another --out") from None
    raise OutputError(f"{path}: exists and is not a {kind} page quadsyn wrote (no quadsyn "
                      "marker in its head); quadsyn never replaces a file it did not write: "
                      "move it or choose another --out")


def _write(path: Path, content: str) -> Path:
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".report-", dir=path.parent)
        with os.fdopen(fd, "w") as f:
            f.write(content)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)         # made by this call: ours
        raise OutputError(f"{path}: cannot write ({exc.strerror})") from None
    return path


def rebuild(run_dir: Path, date: str | None = None) -> Path:
    """Draw ``validate/report.html`` of a run again from its artifacts; returns the page. The
    validate folder must be one quadsyn wrote (its stamp)."""
    from .validate_report import validate_report
    folder, metrics, artifacts, traces = load_run(run_dir)
    target = folder / "report.html"
    with writer_lock(folder.parent):
        mine = _stamped_files(folder)
        if mine is None:
            raise OutputError(f"{folder}: is not a validate folder quadsyn wrote (no {STAMP} "
                              "in it); quadsyn report redraws pages only in its own folders")
        _may_replace(target, "validate", listed="report.html" in mine)
        if "report.html" not in mine:
            raise OutputError(f"{folder}: its stamp does not list report.html; run validate "
                              "again to write it")
        return _write(target, validate_report(metrics, artifacts, traces, date))


def compare_html(runs: list[tuple[str, dict, str]], date: str | None = None) -> str:
    """A page comparing runs ``[(label, metrics, link to its page)]``: per scenario, each
    controller's ranking criterion in every run (best of each run in bold, flags in red), and
    each run's verdict."""
    sections = []
    prov_rows = []
    for label, m, link in runs:
        p = m.get("provenance", {})
        prov_rows.append(f"<tr><td>{html.escape(label)}</td><td>{html.escape(str(p.get('recipe')))}"
                         f"</td><td>{html.escape(str(p.get('recipe_sha256'))[:16])}</td>"
                         f"<td>{html.escape(str(p.get('git_commit')))}</td>"
                         f"<td><a href='{html.escape(link)}'>report</a></td></tr>")
    prov_rows = "".join(prov_rows)
    sections.append("<table><tr><th>run</th><th>recipe</th><th>recipe sha256</th>"
                    f"<th>commit</th><th></th></tr>{prov_rows}</table>")
    if date:
        sections.append(text(f"date {date}"))
    scenarios = list(dict.fromkeys(s for _, m, _ in runs for s in m["scenarios"]))
    for scen in scenarios:
        present = [(label, m["scenarios"][scen]) for label, m, _ in runs
                   if scen in m["scenarios"]]
        keys = {e.get("rank_by", "steady_rmse.position") for _, e in present}
        key = sorted(keys)[0]
        sections.append(f"<h2>Scenario {html.escape(scen)}</h2>"
                        + text(f"Criterion: {verdict.describe(key)} (lower is better)."
                               + ("" if len(keys) == 1 else
                                  " The runs rank by different criteria; shown is " + key)))
        ctrls = list(dict.fromkeys(c for _, e in present for c in e["controllers"]))
        head = "".join(f"<th>{html.escape(lab)}</th>" for lab, _ in present)
        rows = []
        for c in ctrls:
            cells = []
            for _, e in present:
                m = e["controllers"].get(c)
                if m is None:
                    cells.append("<td>–</td>")
                    continue
                best = verdict.ranking(e["controllers"], key)[0][0] == c
                v = html.escape(verdict.shown(key, verdict.value(m, key)))
                f = verdict.flags(m)
                cls = " class='bad'" if f else ""
                v = f"<b>{v}</b>" if best else v
                cells.append(f"<td{cls}>{v}{' (' + html.escape(', '.join(f)) + ')' if f else ''}"
                             "</td>")
            rows.append(f"<tr><td>{html.escape(c)}</td>{''.join(cells)}</tr>")
        sections.append(f"<table><tr><th>controller</th>{head}</tr>{''.join(rows)}</table>")
        sections.extend(f"<p class='note'><b>{html.escape(lab)}</b>: "
                        f"{html.escape(verdict.sentence(scen, e['controllers'], key))}</p>"
                        for lab, e in present)
    return page("quadsyn report — runs side by side", sections, kind="compare")


def check_compare_out(out: Path) -> Path:
    """Refuse ``out`` for the side-by-side page unless it is new or such a page quadsyn wrote."""
    _may_replace(Path(out), "compare")
    return Path(out)


def compare(run_dirs: list[Path], out: Path, date: str | None = None) -> Path:
    """Write the side-by-side page of several runs to ``out`` (new, or a side-by-side page
    quadsyn wrote before)."""
    runs = []
    out = Path(out)
    _may_replace(out, "compare")                       # refused before any work
    for d in run_dirs:
        folder = validate_folder(d)
        link = os.path.relpath(folder / "report.html", out.resolve().parent)
        runs.append((str(Path(d)), json.loads((folder / "metrics.json").read_text()), link))
    with writer_lock(out.parent):
        _may_replace(out, "compare")
        return _write(out, compare_html(runs, date))
