import json

import pytest
import yaml
from helpers import M100, ROOT, needs_m100, run_cli


def test_identify_quickstart_end_to_end(tmp_path):
    code, out, err = run_cli("identify", ROOT / "recipes" / "quickstart.yaml", "--out",
                             tmp_path / "id")
    assert code == 0, err
    model = yaml.safe_load((tmp_path / "id" / "model.yaml").read_text())
    assert model["kind"] == "velocity" and len(model["params"]) == 18
    assert set(model["delay_s"]) == {"u_l", "u_m", "u_n", "omega"}
    assert model["sources"][0]["sha256"]
    metrics = json.loads((tmp_path / "id" / "metrics.json").read_text())
    # the quickstart log is flown on the rigid body behind a PI velocity loop (quadsyn
    # simulate-log), which the first-order model approximates: most of the held-out response is
    # explained (measured 77-97 %), and no axis is fitted below the log's noise of 0.02 m/s
    assert all(v > 70 for v in metrics["validation"]["fit_percent"].values())
    assert all(v > 0.015 for v in metrics["validation"]["rmse"].values())
    html = (tmp_path / "id" / "report.html").read_text()
    assert html.count("data:image/png;base64") >= 2 and "Newey" in html


def test_help_explains_options():
    code, out, _ = run_cli("identify", "--help")
    assert code == 0
    for opt in ("--log", "--out", "recipe", "identify.logs"):
        assert opt in out


def recipe(tmp_path, text):
    p = tmp_path / "r.yaml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("text,message", [
    ("name: a\nidentify: {logs: [x.csv], bogus: 1}\n", r"identify: unknown key 'bogus'"),
    ("name: a\nidentify: {logs: [y.csv]}\n",
     r"identify.logs\[0\].path: file .*y.csv does not exist \(expected a flight log\)"),
    ("name: a\nidentify: {logs: [x.csv], filter_lambda: -1}\n",
     r"identify.filter_lambda should be positive but is -1"),
    ("name: a\nidentify: {logs: [x.csv], structure: wide}\n",
     r"identify.structure should be one of diagonal, full, second_order but is 'wide'"),
    ("identify: {logs: [x.csv]}\n", r"recipe: missing required key 'name'"),
    ("name: a\n  bad: [\n", r"not valid YAML"),
    ("name: a\n", r"has no simulate_log, identify, synthesize or validate section"),
    ("name: ..\nidentify: {logs: [x.csv]}\n", r"name should be a name of 1-64 letters"),
])
def test_bad_recipes_exit_2_with_one_line(tmp_path, text, message):
    import re
    (tmp_path / "x.csv").write_text("t\n")          # exists: the error is the one named
    code, out, err = run_cli("identify", recipe(tmp_path, text), "--out", tmp_path / "o")
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert re.search(message, lines[0]), lines[0]
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_missing_column_exit_2(tmp_path):
    (tmp_path / "x.csv").write_text("t,x,y\n0,1,2\n")
    code, _, err = run_cli("identify", recipe(tmp_path, "name: a\nidentify: {logs: [x.csv]}\n"))
    assert code == 2 and "x.csv: missing column 'z'" in err


def test_ulog_without_setpoints_exit_2(tmp_path):
    from helpers import PX4
    if not PX4.is_file():
        pytest.skip("no PX4 log")
    code, _, err = run_cli("identify", recipe(tmp_path, f"name: a\nidentify: {{logs: [{PX4}]}}\n"),
                           "--out", tmp_path / "o")
    assert code == 2
    assert "missing topics trajectory_setpoint and vehicle_local_position_setpoint" in err


@needs_m100
def test_log_option_overrides_recipe_logs(tmp_path):
    p = recipe(tmp_path, f"name: a\nidentify: {{logs: [nope.csv], validation_logs: "
                         f"[{M100 / 'Test4.mat'}]}}\n")
    code, _, err = run_cli("identify", p, "--log", M100 / "Test2.mat", "--out", tmp_path / "o")
    assert code == 0, err
    m = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert m["validation"]["rmse"]["u_l"] < 0.146
    # the adequacy line of each axis flags exactly the baselines the model loses to on Test4
    for a, row in m["adequacy"].items():
        for key, label in (("arx22", "ARX(2, 2)"), ("command", "response = command")):
            loses = m["validation"]["rmse"][a] > m["baselines"][key]["validation"]["rmse"][a]
            assert any(f.startswith(f"loses to {label}") for f in row["flags"]) == loses, a
        assert row["excitation"]["beyond"] == []           # the recipe has no scenarios
    page = (tmp_path / "o" / "report.html").read_text()
    assert "Is the model good enough?" in page and page.count("flag: ") == sum(
        len(r["flags"]) for r in m["adequacy"].values())


def _bad_csv(tmp_path, mutate):
    from quadsyn.synthetic import synthetic_flight, to_csv_frame
    df = to_csv_frame(synthetic_flight(20.0, 30.0, seed=3))
    df = mutate(df)
    df.to_csv(tmp_path / "bad.csv", index=False)
    return recipe(tmp_path, "name: a\nidentify: {logs: [bad.csv]}\n")


def _set(df, rows, col, value):
    df.loc[rows, col] = value
    return df


@pytest.mark.parametrize("mutate,message", [
    (lambda d: _set(d, slice(0, 400), "x", float("nan")), r"bad.csv: \d+ of 600 samples hold NaN"),
    (lambda d: _set(d, 7, "t", 0.0), r"bad.csv: time is not increasing: t\[7\]"),
    (lambda d: _set(d, slice(300, None), "t", d["t"] + 5.0), r"bad.csv: gap of 5.03 s at t ="),
    (lambda d: d.iloc[:20], r"bad.csv: too short to fit: 20 samples"),
    (lambda d: d.drop(columns=["omega_ref"]), r"bad.csv: missing column 'omega_ref'"),
])
def test_bad_logs_exit_2_naming_the_file(tmp_path, mutate, message):
    import re
    code, _, err = run_cli("identify", _bad_csv(tmp_path, mutate), "--out", tmp_path / "o")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert re.search(message, err), err
    assert not (tmp_path / "o").exists()


def test_repaired_log_warns_and_succeeds(tmp_path):
    p = _bad_csv(tmp_path, lambda d: _set(d, [10, 11], "vx", float("nan")))
    code, _, err = run_cli("identify", p, "--out", tmp_path / "o")
    assert code == 0
    assert "warning: " in err and "dropped 2 sample(s) with NaN or inf values" in err


@pytest.mark.parametrize("name", sorted(p.stem for p in (ROOT / "recipes").glob("*.yaml")))
def test_check_passes_every_shipped_recipe(name, tmp_path):
    import yaml as _yaml
    path = ROOT / "recipes" / f"{name}.yaml"
    if "shared/data" in path.read_text() and not (M100 / "Test2.mat").is_file():
        pytest.skip("the recipe reads ../shared/data, which is absent here")
    doc = _yaml.safe_load(path.read_text())
    code, out, err = run_cli("check", path, cwd=tmp_path)
    assert code == 0, err
    n_c = len((doc.get("synthesize") or {}).get("controllers", []))
    n_s = len((doc.get("validate") or {}).get("scenarios", []))
    assert out.strip() == f"{path}: ok ({n_c} controllers, {n_s} scenarios)"
    assert list(tmp_path.iterdir()) == []                 # check runs nothing, writes nothing


def test_check_refuses_a_bad_recipe_with_exit_2(tmp_path):
    text = (ROOT / "recipes" / "terminal_region.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("type: setpoint", "type: setpiont", 1))
    code, out, err = run_cli("check", bad, cwd=tmp_path)
    assert code == 2 and out == ""
    assert err.strip() == (f"error: {bad}: validate.scenarios[0].reference.type should be one of "
                           "lissajous, setpoint, steps, figure_eight, csv, log but is 'setpiont' "
                           "(did you mean 'setpoint'?)")


def test_error_line_elides_long_words():
    from quadsyn.cli import LONG_WORD, one_line
    path = "/tmp/" + "o" * 300
    line = one_line(f"{path}: exists and\nis not a folder")
    assert "\n" not in line and len(line) < 200
    assert line.startswith("/tmp/" + "o" * 55 + "...") and line.endswith("is not a folder")
    assert one_line("short words stay") == "short words stay"
    assert max(map(len, line.split(" "))) <= LONG_WORD


def test_sigterm_cleans_up_as_ctrl_c_does_and_exits_143(tmp_path, capsys):
    import os
    import signal
    import time

    import typer

    from quadsyn import cli
    from quadsyn.artifacts import staged_dir

    def stage():
        with staged_dir(tmp_path / "validate") as tmp:
            (tmp / "trace.csv").write_text("t\n0\n")
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(10)                    # the handler raises before this returns
    previous = signal.getsignal(signal.SIGTERM)
    try:
        with pytest.raises(typer.Exit) as exc:
            cli._guard(stage, quiet=True)
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert exc.value.exit_code == 143
    assert list(tmp_path.iterdir()) == []
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["terminated: the stage under way wrote nothing; finished stages are kept"]
