"""A closed stdout or stderr never stops the work or loses an artifact (issue 20, item 7).

Each test runs ``python -m quadsyn.cli`` in a real process whose stdout or stderr reader goes
away (a pipe closed before anything is written, ``| head``, ``2>&-``): the stages still finish,
their artifacts are written, nothing prints a traceback, and the exit code is the stage's, or
141 (128 + SIGPIPE) when stdout was closed before quadsyn wrote its result lines.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "tests" / "hostile" / "corpus" / "_shared" / "model.yaml"
RECIPE = """name: pipes
model: model.yaml
synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
validate:
  dt: 0.01
  scenarios:
    - name: s
      duration_s: 1
      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], z: [0.5, 0.2, 1], psi: 0}
      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}
      plant: model
      controllers: [kin]
"""
CLI = [sys.executable, "-m", "quadsyn.cli"]


@pytest.fixture
def recipe(tmp_path):
    shutil.copy(MODEL, tmp_path / "model.yaml")
    (tmp_path / "r.yaml").write_text(RECIPE)
    return tmp_path / "r.yaml"


def _closed_reader(args, cwd, which="stdout"):
    """Run the CLI with ``which`` a pipe whose read end is closed before the child writes
    (the child takes a second to import): every write it makes meets a closed pipe."""
    other = "stderr" if which == "stdout" else "stdout"
    p = subprocess.Popen([*CLI, *args], cwd=cwd, text=True,
                         **{which: subprocess.PIPE, other: subprocess.PIPE})
    getattr(p, which).close()
    rest = getattr(p, other).read()
    return p.wait(timeout=300), rest


def _artifacts_written(out: Path):
    assert (out / "validate" / "report.html").is_file()
    assert (out / "validate" / "metrics.json").is_file()
    assert (out / "synthesize" / "kin.yaml").is_file()


def test_check_with_stdout_closed_exits_141_without_traceback(recipe):
    code, err = _closed_reader(["check", "r.yaml"], recipe.parent)
    assert code == 141, err
    assert err == ""                                  # no BrokenPipeError, no traceback


def test_refusal_with_stdout_closed_keeps_exit_2(recipe):
    recipe.write_text(RECIPE.replace("duration_s: 1", "duration_s: -1"))
    code, err = _closed_reader(["check", "r.yaml"], recipe.parent)
    assert code == 2
    assert err.startswith("error: r.yaml: validate.scenarios[0].duration_s") and \
        len(err.strip().splitlines()) == 1


def test_run_with_stdout_closed_finishes_every_stage(recipe):
    code, err = _closed_reader(["run", "r.yaml", "--out", "out"], recipe.parent)
    assert code == 141, err
    assert "Traceback" not in err and "error" not in err
    _artifacts_written(recipe.parent / "out")


def test_run_with_progress_and_stderr_pipe_closed_finishes(recipe):
    code, out = _closed_reader(["--progress", "run", "r.yaml", "--out", "out"], recipe.parent,
                               which="stderr")
    assert code == 0
    assert out.splitlines() == ["synthesize: wrote out/synthesize (kin)",
                                "validate: wrote out/validate/report.html"]
    _artifacts_written(recipe.parent / "out")


@pytest.mark.parametrize("redirect, code", [("2>&-", 0), ("2>&- >&-", 0), ("| head -c0", 141),
                                            ("2>&1 | head -n1", 141)])
def test_run_through_a_shell_pipe_or_closed_stream(recipe, redirect, code):
    """``2>&-`` closes the descriptor itself (``stderr=DEVNULL`` would not): the progress lines
    go nowhere, and no file opened later takes descriptor 2."""
    cmd = " ".join(CLI) + f" --progress run r.yaml --out out {redirect}; echo rc=$?"
    if "|" in redirect:
        cmd = f"set -o pipefail; {cmd}"
    p = subprocess.run(["bash", "-c", cmd], cwd=recipe.parent, capture_output=True, text=True,
                       timeout=300)
    lines = p.stdout.strip().splitlines()
    assert lines[-1] == f"rc={code}", (p.stdout, p.stderr)
    if redirect == "2>&-":                    # the result lines only: progress stays off stdout
        assert lines[:-1] == ["synthesize: wrote out/synthesize (kin)",
                              "validate: wrote out/validate/report.html"], p.stdout
    assert "Traceback" not in p.stdout + p.stderr
    _artifacts_written(recipe.parent / "out")
    for f in (recipe.parent / "out").rglob("*"):
        if f.is_file():
            assert b"synthesize: kin (kinematic)" not in f.read_bytes(), f   # no progress in it


def test_stdout_on_a_full_disk_is_exit_2_naming_stdout(recipe):
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")
    with open("/dev/full", "w") as full:
        p = subprocess.run([*CLI, "check", "r.yaml"], cwd=recipe.parent, stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=300)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [
        "error: stdout: cannot write (No space left on device): the result lines are lost; the "
        "command finished and wrote its artifacts"]


def test_progress_to_a_closed_stream_never_raises():
    from quadsyn import progress

    class Gone:
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

        def flush(self):
            raise BrokenPipeError(32, "Broken pipe")

        def isatty(self):
            return False

    reporter = progress.Reporter(Gone())
    progress.install(reporter)
    try:
        with progress.task("validate", 2) as step:
            step("s x kin")
            step("s x kin", done=True)
        progress.note("a note")
        with progress.compiling("solver"):
            pass
    finally:
        progress.install(None)
    assert reporter.console.file.broken
