"""The scripts in examples/ run as `python examples/<name>.py OUT_DIR` and print what they say:
finite numbers under the expected table headers, and nothing written outside OUT_DIR."""

import math
import os
import subprocess
import sys

import pytest
from helpers import ROOT

EXAMPLES = ROOT / "examples"
TIMEOUT_S = 900


def run_example(name, tmp_path, *args):
    """(stdout lines) of the example run with cwd ``tmp_path``, ``args`` and OUT_DIR
    ``tmp_path/out``."""
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)}
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args), str(out)],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
    assert p.returncode == 0, f"{name} failed:\n{p.stdout}\n{p.stderr}"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["out"], \
        f"{name} wrote outside OUT_DIR: {sorted(x.name for x in tmp_path.iterdir())}"
    return p.stdout.splitlines()


def numbers(line: str) -> list[float]:
    vals = []
    for word in line.split():
        try:
            vals.append(float(word))
        except ValueError:
            pass
    return vals


def table(lines, header: list[str], n_rows: int | None = None):
    """The rows (lists of words) printed under the line whose words are ``header``."""
    start = next((i for i, line in enumerate(lines) if line.split() == header), None)
    assert start is not None, f"no table header {header} in:\n" + "\n".join(lines)
    rows = []
    for line in lines[start + 1:]:
        words = line.split()
        if len(words) != len(header):
            break
        rows.append(words)
    if n_rows is not None:
        assert len(rows) == n_rows, f"{len(rows)} rows under {header}, expected {n_rows}"
    return rows


def finite(values):
    return all(math.isfinite(float(v)) for v in values)


def test_examples_are_short_and_take_an_out_dir():
    for path in sorted(EXAMPLES.glob("*.py")):
        text = path.read_text()
        assert len(text.splitlines()) <= 60, f"{path.name} is longer than 60 lines"
        assert "sys.argv" in text and "tempfile" in text, path.name
    assert {p.name for p in EXAMPLES.glob("*.py")} >= {"identify_csv.py",
                                                         "compare_controllers.py",
                                                         "dask_sweep.py"}


def test_identify_csv(tmp_path):
    lines = run_example("identify_csv.py", tmp_path, ROOT / "data" / "quickstart_flight.csv")
    assert lines[0].startswith("model of quickstart_flight.csv: diagonal, 8 parameters")
    params = table(lines, ["parameter", "value", "stderr"], 8)
    assert [r[0] for r in params] == ["p1", "p3", "p5", "p8", "p9", "p11", "p13", "p18"]
    for name, value, se in params:
        assert finite([value, se]) and float(value) > 0 and float(se) > 0, (name, value, se)
    delays = table(lines, ["axis", "delay_s", "stderr", "fit_%"], 4)
    assert [r[0] for r in delays] == ["u_l", "u_m", "u_n", "omega"]
    for row in delays:
        assert finite(row[1:]) and 0 <= float(row[1]) < 1 and float(row[3]) > 50, row
    assert (tmp_path / "out" / "identify" / "model.yaml").is_file()
    assert lines[-1].startswith("at hover, u_l_ref = 0.5 m/s: d(mu)/dt =")
    rates = numbers(lines[-1].split("=")[-1].replace("[", " ").replace("]", " "))
    assert len(rates) == 4 and finite(rates) and rates[0] > 0, lines[-1]


def test_compare_controllers(tmp_path):
    lines = run_example("compare_controllers.py", tmp_path)
    header = ["scenario", "controller", "x", "y", "z", "psi", "position", "steady"]
    rows = table(lines, header, 2)
    assert [r[1] for r in rows] == ["kin", "dyn"]
    for row in rows:
        assert row[0] == "lissajous" and finite(row[2:]) and 0 < float(row[6]) < 5, row
    assert any(line.startswith("controller dyn: level velocity") for line in lines)
    assert (tmp_path / "out" / "run" / "validate" / "metrics.json").is_file()


def test_dask_sweep(tmp_path):
    pytest.importorskip("distributed")
    lines = run_example("dask_sweep.py", tmp_path)
    assert "4 draws, 0 failed (seed 0)" in lines
    rows = table(lines, ["axis", "p5", "p50", "p95"], 5)
    by_axis = {r[0]: [float(v) for v in r[1:]] for r in rows}
    assert set(by_axis) == {"x", "y", "z", "psi", "position"}
    for axis, (p5, p50, p95) in by_axis.items():
        assert finite([p5, p50, p95]) and 0 <= p5 <= p50 <= p95, (axis, p5, p50, p95)
    assert by_axis["position"][1] > 0
    assert (tmp_path / "out" / "validate" / "draws.csv").is_file()
