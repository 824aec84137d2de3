"""The CLI's conventions: --version, python -m quadsyn, shell completion, and --json on every
command (stdout one JSON object, the human lines on stderr, errors exit 2 with a JSON error)."""

import json
import subprocess
import sys

import pytest
from helpers import ROOT, run_cli
from typer.testing import CliRunner

from quadsyn import __version__
from quadsyn.cli import app

# a pipeline small enough to run every stage in seconds: a 20 s simulated log, one kinematic
# controller, one 3 s scenario on the identified model
TINY = """name: tiny
simulate_log:
  out: flight.csv
  plant: {type: model, path: model.yaml}
  duration_s: 20
  rate_hz: 30
  seed: 3
identify: {logs: [flight.csv], refine: none, delay: none}
synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
validate:
  dt: 0.02
  scenarios:
    - {name: hover, duration_s: 3, reference: {type: setpoint, position: [0, 0, 1]},
       initial: {eta: [0, 0, 0, 0]}, controllers: [kin]}
"""


def cli(*args, cwd):
    """(exit code, stdout, stderr) of the CLI run in this process in folder ``cwd``."""
    import os
    here = os.getcwd()
    os.chdir(cwd)
    try:
        r = CliRunner().invoke(app, [str(a) for a in args])
    finally:
        os.chdir(here)
    return r.exit_code, r.stdout, r.stderr


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    import yaml

    from quadsyn.models.velocity import VelocityModel
    from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS
    folder = tmp_path_factory.mktemp("tiny")
    model = VelocityModel(TRUE_PARAMS, delay_s=TRUE_DELAY)
    (folder / "model.yaml").write_text(yaml.safe_dump(model.to_dict()))
    (folder / "r.yaml").write_text(TINY)
    return folder


def _doc(code, out, err, command):
    doc = json.loads(out)                         # stdout is one JSON object and nothing else
    assert doc["command"] == command and doc["exit_code"] == code and doc["ok"] == (code == 0)
    return doc


def test_every_command_has_json(tiny):
    names = {c.name for c in app.registered_commands}
    assert {"simulate-log", "identify", "synthesize", "validate", "run", "report", "check",
            "recover-law", "export", "inspect"} <= names
    for c in app.registered_commands:
        r = CliRunner().invoke(app, [c.name, "--help"])
        assert r.exit_code == 0 and "--json" in r.stdout, c.name


def test_json_summaries_of_the_pipeline(tiny):
    code, out, err = cli("simulate-log", "r.yaml", "--json", cwd=tiny)
    doc = _doc(code, out, err, "simulate-log")
    assert code == 0, err
    assert doc["written"] == [str(tiny / "flight.csv")] and (tiny / "flight.csv").is_file()
    assert "simulate-log: wrote" in err and doc["lines"][0].startswith("simulate-log: wrote")

    code, out, err = cli("check", "r.yaml", "--json", cwd=tiny)
    doc = _doc(code, out, err, "check")
    assert doc["verdict"] == "ok" and doc["controllers"] == ["kin"]
    assert doc["scenarios"] == ["hover"] and doc["logs"] == [str(tiny / "flight.csv")]

    code, out, err = cli("inspect", "flight.csv", "--json", cwd=tiny)
    doc = _doc(code, out, err, "inspect")
    assert doc["verdict"] == "reads" and doc["time"]["samples"] == doc["identify"]["samples"]

    code, out, err = cli("identify", "r.yaml", "--json", cwd=tiny)
    doc = _doc(code, out, err, "identify")
    assert code == 0, err
    folder = tiny / "runs" / "tiny" / "identify"
    assert doc["folder"] == str(folder)
    assert doc["written"] == [str(folder / n) for n in ("model.yaml", "metrics.json",
                                                        "report.html")]
    m = json.loads((folder / "metrics.json").read_text())
    assert doc["metrics"]["validation"]["rmse"] == m["validation"]["rmse"]

    code, out, err = cli("synthesize", "r.yaml", "--json", cwd=tiny)
    doc = _doc(code, out, err, "synthesize")
    assert code == 0, err
    assert doc["controllers"] == ["kin"]
    assert doc["written"] == [str(tiny / "runs" / "tiny" / "synthesize" / "kin.yaml")]

    code, out, err = cli("validate", "r.yaml", "--json", cwd=tiny)
    doc = _doc(code, out, err, "validate")
    assert code == 0, err
    m = json.loads((tiny / "runs" / "tiny" / "validate" / "metrics.json").read_text())
    kin = m["scenarios"]["hover"]["controllers"]["kin"]
    assert m["scenarios"]["hover"]["rank_by"] == "steady_rmse.position"
    value = kin["steady_rmse"]["position"]
    assert doc["verdict"] == {"hover": {"best": "kin", "by": "steady_rmse.position",
                                        "value": value, "diverged": []}}
    assert doc["metrics"]["hover"]["kin"]["rmse"] == kin["rmse"]
    assert doc["metrics"]["hover"]["kin"]["diverged"] is False

    code, out, err = cli("report", "runs/tiny", "--json", cwd=tiny)
    doc = _doc(code, out, err, "report")
    assert code == 0, err
    assert doc["written"] == [str(tiny / "runs" / "tiny" / "validate" / "report.html")]

    code, out, err = cli("export", "runs/tiny/synthesize/kin.yaml", "--out", "c", "--json",
                         cwd=tiny)
    doc = _doc(code, out, err, "export")
    assert code == 0, err
    files = sorted(str(p) for p in (tiny / "c").rglob("*") if p.is_file())
    assert sorted(doc["written"]) == [f for f in files if "/." not in f]   # marks left out
    assert any(f.endswith(".h") for f in doc["written"])
    code, out, err = cli("export", "runs/tiny/identify/model.yaml", "--format", "json", "--out",
                         "m", "--json", cwd=tiny)                # the model export too
    doc = _doc(code, out, err, "export")
    assert code == 0, err
    assert doc["written"] == [str(tiny / "m" / "quadsyn_model.json")]

    code, out, err = cli("run", "r.yaml", "--out", "run2", "--json", cwd=tiny)
    doc = _doc(code, out, err, "run")
    assert code == 0, err
    assert set(doc["stages"]) == {"identify", "synthesize", "validate"}
    assert doc["verdict"]["hover"]["best"] == "kin"


def test_json_errors_exit_2_with_an_error_object(tiny):
    code, out, err = cli("recover-law", "r.yaml", "--json", cwd=tiny)
    doc = _doc(code, out, err, "recover-law")
    assert code == 2 and doc["error"] == err.strip() and "has no flown_law controller" in err
    code, out, err = cli("--json", "identify", "missing.yaml", cwd=tiny)     # either place
    doc = _doc(code, out, err, "identify")
    assert code == 2 and doc["error"].startswith("error: missing.yaml")
    assert set(doc) == {"command", "exit_code", "ok", "error", "lines"}


def test_version_module_and_completion(monkeypatch):
    code, out, err = run_cli("--version")
    assert code == 0 and out.strip() == f"quadsyn {__version__}"
    p = subprocess.run([sys.executable, "-m", "quadsyn", "--version"], capture_output=True,
                       text=True, cwd=ROOT)
    assert p.returncode == 0 and p.stdout.strip() == f"quadsyn {__version__}"
    p = subprocess.run([sys.executable, "-m", "quadsyn", "inspect", "--help"],
                       capture_output=True, text=True)
    assert p.returncode == 0 and "--json" in p.stdout
    # --show-completion detects the user's shell from the process tree (shellingham), which a
    # test run under a job runner may not have: the shell is given here as a user's would be
    import typer.completion
    monkeypatch.setattr(typer.completion, "_get_shell_name", lambda: "bash")
    r = CliRunner().invoke(app, ["--show-completion"], prog_name="quadsyn")
    assert r.exit_code == 0, r.output
    assert "_QUADSYN_COMPLETE=complete_bash" in r.stdout
    assert "complete -o default -F _quadsyn_completion quadsyn" in r.stdout
    # what the script bash sources answers: the commands that start with "ins"
    import os
    env = {**os.environ, "_QUADSYN_COMPLETE": "complete_bash", "COMP_WORDS": "quadsyn ins",
           "COMP_CWORD": "1"}
    p = subprocess.run([sys.executable, "-c", "import sys; sys.argv[0] = 'quadsyn'; "
                        "from quadsyn.cli import main; main()"], capture_output=True, text=True,
                       env=env)
    assert p.stdout.split() == ["inspect"], (p.stdout, p.stderr)
