import json
import re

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
