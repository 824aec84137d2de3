import json
import re

import pytest
from helpers import run_cli

from quadsyn.report.rebuild import compare_html, load_run

DATE = re.compile(r"<tr><td>date</td><td>[^<]*</td></tr>")


def test_report_rebuilds_the_page_the_stage_wrote(quickstart_pages, tmp_path):
    page = quickstart_pages / "validate" / "report.html"
    before = page.read_text()
    code, out, err = run_cli("report", quickstart_pages, "--quiet")
    assert code == 0, err
    assert out.strip() == f"report: wrote {page}"
    after = page.read_text()
    # the same page, figure for figure, but for the date line
    assert DATE.sub("", after) == DATE.sub("", before)
    assert len(DATE.findall(after)) == 1


def test_runs_side_by_side(quickstart_pages, tmp_path):
    folder, metrics, artifacts, traces = load_run(quickstart_pages)
    runs = {(s, c) for s, e in metrics["scenarios"].items() for c in e["controllers"]}
    assert set(artifacts) == {"kin", "dyn"} and set(traces) == runs
    assert ("lissajous", "dyn") in runs
    worse = json.loads(json.dumps(metrics))
    worse["scenarios"]["lissajous"]["controllers"]["dyn"]["constraint_violations"] = 3
    html = compare_html([("a", metrics, "a.html"), ("b", worse, "b.html")])
    rmse = metrics["scenarios"]["lissajous"]["controllers"]["dyn"]["windows"]["steady_rmse"]
    shown = f"{rmse['position']:.4g} m"
    # dyn is best in both runs (bold); in run b it is flagged in red with its violations
    assert f"<td><b>{shown}</b></td>" in html
    assert f"<td class='bad'><b>{shown}</b> (3 constraint violations)</td>" in html
    code, out, err = run_cli("report", quickstart_pages, quickstart_pages, "--out",
                             tmp_path / "cmp.html", "--quiet")
    assert code == 0, err
    assert out.strip().splitlines()[-1] == f"report: wrote {tmp_path / 'cmp.html'}"


def test_report_refuses_a_folder_that_is_not_a_run(tmp_path):
    code, out, err = run_cli("report", tmp_path)
    assert code == 2
    assert err.strip() == (f"error: {tmp_path}: is not a run folder (no validate/metrics.json "
                           "and no metrics.json in it)")


USER_FILES = {
    "thesis.tex": "\\documentclass{article}\n\\begin{document}mine\\end{document}\n",
    "report-compare.html": "<!doctype html><html><head><title>my own page</title></head>"
                           "<body>mine</body></html>\n",
    "notes.html": "<html><head></head><body>quadsyn report — runs side by side</body></html>",
    "other-kind.html": "<!doctype html><html><head><meta charset='utf-8'><meta name='generator' "
                       "content='quadsyn validate page, format 1'></head><body></body></html>",
    "marker-in-body.html": "<html><head></head><body><meta name='generator' content='quadsyn "
                           "compare page, format 1'></body></html>",
    "empty.html": "",
}


@pytest.mark.parametrize("name", sorted(USER_FILES))
def test_report_never_replaces_a_file_it_did_not_write(quickstart_pages, tmp_path, name):
    """`report RUN RUN2 --out thesis.tex` replaced the user's thesis with HTML; without --out
    an existing report-compare.html in the working folder was replaced too (issue 20)."""
    user = tmp_path / name
    user.write_text(USER_FILES[name])
    page = quickstart_pages / "validate" / "report.html"
    before = page.read_bytes()
    args = ["--out", user] if name != "report-compare.html" else []   # the default name
    code, out, err = run_cli("report", quickstart_pages, quickstart_pages, *args, "--quiet",
                             cwd=tmp_path)
    assert code == 2, err
    assert out == ""
    assert err.strip() == (f"error: {user if args else name}: exists and is not a compare page "
                           "quadsyn wrote (no quadsyn marker in its head); quadsyn never replaces "
                           "a file it did not write: move it or choose another --out")
    assert user.read_text() == USER_FILES[name]
    assert page.read_bytes() == before                   # refused before any page is redrawn
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


@pytest.mark.parametrize("kind", ["folder", "symlink"])
def test_report_out_that_is_not_a_regular_file_is_refused(quickstart_pages, tmp_path, kind):
    target = tmp_path / "t.html"
    if kind == "folder":
        target.mkdir()
    else:
        (tmp_path / "real.html").write_text("mine")
        target.symlink_to(tmp_path / "real.html")
    code, _, err = run_cli("report", quickstart_pages, quickstart_pages, "--out", target,
                           "--quiet")
    assert code == 2, err
    assert "t.html: exists and is not a regular file; quadsyn never replaces it" in err
    assert target.is_dir() if kind == "folder" else (target.is_symlink() and
                                                     target.read_text() == "mine")


def test_report_replaces_its_own_side_by_side_page(quickstart_pages, tmp_path):
    target = tmp_path / "cmp.html"
    for _ in range(2):
        code, _, err = run_cli("report", quickstart_pages, quickstart_pages, "--out", target,
                               "--quiet")
        assert code == 0, err
    assert "<meta name='generator' content='quadsyn compare page, format 1'>" in \
        target.read_text()[:2000]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cmp.html"]


def test_report_redraws_pages_only_in_folders_quadsyn_wrote(quickstart_pages, tmp_path):
    """A folder of the user's holding metrics.json and traces (copied, no stamp) is not
    quadsyn's: its report.html is never replaced."""
    import shutil
    mine = tmp_path / "mine"
    shutil.copytree(quickstart_pages / "validate", mine)
    (mine / ".quadsyn-stage").unlink()
    (mine / "report.html").write_text("my edited page")
    code, _, err = run_cli("report", mine, "--quiet")
    assert code == 2, err
    assert err.strip() == (f"error: {mine}: is not a validate folder quadsyn wrote (no "
                           ".quadsyn-stage in it); quadsyn report redraws pages only in its own "
                           "folders")
    assert (mine / "report.html").read_text() == "my edited page"
