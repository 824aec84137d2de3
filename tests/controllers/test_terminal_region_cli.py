"""The terminal-region family via the command line: refused recipes, and quadsyn run end to end."""

import copy
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from helpers import ROOT, run_cli

BASE = yaml.safe_load((ROOT / "recipes" / "terminal_region.yaml").read_text())
TRN, QIH = BASE["synthesize"]["controllers"]
FLOAT = r"-?\d+(\.\d+)?(e-?\d+)?"

# (controller overrides, which controller, pattern the single stderr line must match); the
# quasi-infinite refusals (kappa, K shape) are tested in-process in test_terminal_region_nmpc.py
REFUSED = {
    "poles_outside_S_delta": (
        {"poles": [[-1, -0.5], [-16, -0.5], [-16, -0.5]]}, TRN,
        r"synthesize\.controllers\[0\]\.poles: axis x poles \(-1, -0\.5\) are outside S_delta for "
        r"delta_s = 0\.1 \(Lemma 2: lambda2/\(1-lambda1\) = 39\.01 > "
        r"\(1-\|lambda4\|\)/\(-lambda3\) = 3\.051\)"),
    "U_too_large_for_eps_c": (
        {"U": [1.2, 1.2, 1.2]}, TRN,
        r"synthesize\.controllers\[0\]\.U: U = \[1\.2, 1\.2, 1\.2\] is too large for "
        r"eps_c = 10 deg \(Lemma 1: sqrt\(Ux\^2 \+ Uy\^2\) = 1\.697 > "
        r"\(g - Uz\) tan\(eps_c\) = 1\.518\)"),
    "U_too_large_for_T_limit": (
        {"U": [1.0, 1.0, 1.0], "T_limit": 10.5}, TRN,
        r"synthesize\.controllers\[0\]\.U: U = \[1\.0, 1\.0, 1\.0\] is too large for "
        r"T_limit = 10\.5 \(Lemma 1: sqrt\(Ux\^2 \+ Uy\^2 \+ \(Uz \+ g\)\^2\) = 10\.9 > 10\.5\)"),
    "X_over_V_outside_interval": (
        {"V": [0.033, 0.05, 0.033]}, TRN,
        r"synthesize\.controllers\[0\]: axis y X/V = 0\.066/0\.05 = 1\.32 is outside the "
        r"ratio interval \[1\.965, 2\.126\] for delta_s = 0\.1 "
        r"\(Lemma 2: lambda2/\(1-lambda1\) <= X/V <= \(1-\|lambda4\|\)/\(-lambda3\)\)"),
    "X_V_too_large_for_U": (
        {"X": [0.066, 0.066, 0.13], "V": [0.033, 0.033, 0.065]}, TRN,
        rf"synthesize\.controllers\[0\]: axis z K_p X_tilde \+ K_d V_tilde = "
        rf"8\*{FLOAT} \+ 16\.5\*{FLOAT} = 2\.1\d* > U = 1\.088 \(Lemma 2\)"),
    "unknown_key": (
        {"Qx": [1, 1, 1, 1, 1, 1]}, TRN,
        r"synthesize\.controllers\[0\]: unknown key 'Qx' \(did you mean 'Q'\? expected one of: "
        r".*\bQ\b.*\)"),
}


def _recipe(tmp_path: Path, controller: dict, name: str = "refused") -> Path:
    doc = {"name": name, "synthesize": {"controllers": [controller]}}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def test_refused_recipes_exit_2_with_one_line(tmp_path):
    """Every refusal, each in its own ``quadsyn synthesize`` subprocess (run concurrently, each
    into a folder of its own: one writer per folder, so siblings would refuse each other)."""
    procs = {}
    for i, (case, (overrides, base, _)) in enumerate(REFUSED.items()):
        spec = {**copy.deepcopy(base), **overrides}
        path = _recipe(tmp_path, spec, case)
        (tmp_path / f"o{i}").mkdir()
        out = tmp_path / f"o{i}" / "out"
        procs[case] = (path, out, subprocess.Popen(
            [sys.executable, "-m", "quadsyn.cli", "synthesize", str(path), "--out", str(out)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
    for case, (path, out, proc) in procs.items():
        stdout, stderr = proc.communicate(timeout=900)     # a hang guard: 8 at once on 2 cores
        assert proc.returncode == 2, (case, stderr)
        lines = stderr.strip().splitlines()
        assert len(lines) == 1, (case, stderr)
        assert lines[0].startswith(f"error: {path}: "), (case, lines[0])
        assert re.search(REFUSED[case][2], lines[0]), (case, lines[0])
        assert "Traceback" not in stderr and stdout == ""
        assert not out.exists(), case                                   # nothing half-written
        assert not any(p.name.startswith(f".{out.name}") for p in out.parent.iterdir()), case


def _small_recipe(tmp_path: Path) -> Path:
    doc = copy.deepcopy(BASE)
    doc["name"] = "trn-small"
    by_name = {s["name"]: s for s in doc["validate"]["scenarios"]}
    # 4 s: with the vertical thrust cost slides-start settles at 3.03 s (2.97 s with the slides')
    doc["validate"]["scenarios"] = [dict(by_name["slides-start"], duration_s=4),
                                    dict(by_name["far-moving"], duration_s=4)]
    path = tmp_path / "trn-small.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("trn_run")
    code, out, err = run_cli("run", _small_recipe(tmp), "--out", tmp / "run")
    assert code == 0, err
    return tmp / "run", out


def test_run_writes_the_stable_synthesis_keys(small_run):
    root, out = small_run
    assert "synthesize: wrote" in out and "validate: wrote" in out
    trn = yaml.safe_load((root / "synthesize" / "trn.yaml").read_text())
    qih = yaml.safe_load((root / "synthesize" / "qih.yaml").read_text())
    assert trn["type"] == "terminal_region_nmpc" and trn["level"] == "thrust_attitude"
    for k in ("U", "X", "V", "X_tilde", "V_tilde"):
        assert len(trn[k]) == 3, k
    assert [len(r) for r in trn["K"]] == [6, 6, 6]
    for k in ("Q_star", "P"):
        assert len(trn[k]) == 6 and all(len(r) == 6 for r in trn[k]), k
    assert trn["U"] == pytest.approx([1.0875] * 3, abs=5e-5)
    assert trn["X_tilde"] == pytest.approx([0.0666] * 3, abs=5e-5)
    assert trn["terminal_set_volume"] == pytest.approx((4 * 0.066 * 0.033) ** 3)
    assert (trn["certificate"]["passed"]
            and not trn["certificate"]["checks"]["C2_returning_zoh"]["passed"])
    assert qih["type"] == "quasi_infinite_nmpc"
    assert [len(r) for r in qih["K"]] == [6, 6, 6] and len(qih["P"]) == 6
    assert qih["alpha"] > 0 and qih["terminal_set_volume"] > 0 and qih["certificate"]["passed"]
    assert qih["volume_ratios"]["trn"]["R_delta_over_Omega"] == pytest.approx(
        trn["terminal_set_volume"] / qih["terminal_set_volume"])


def test_run_closed_loops_meet_the_terminal_constraint(small_run):
    root, _ = small_run
    metrics = json.loads((root / "validate" / "metrics.json").read_text())
    runs = [(s, c, m) for s, e in metrics["scenarios"].items() for c, m in e["controllers"].items()]
    assert {(s, c) for s, c, _ in runs} == {(s, c) for s in ("slides-start", "far-moving")
                                            for c in ("trn", "qih")}
    for s, c, m in runs:
        d = m["diagnostics"]
        assert m["constraint_violations"] == 0 and m["solver_failures"] == 0, (s, c)
        assert not m["diverged"], (s, c)
        assert d["control_steps"] == 40, (s, c)                      # 4 s at delta = 0.1 s
        assert d["terminal_constraint_ok_steps"] == d["control_steps"], (s, c)
        solved = d.get("status_solved_steps", 0) + d.get("status_feasible_steps", 0)
        assert solved == d["control_steps"], (s, c)
        assert d["fallback_steps"] == 0, (s, c)
        assert d["terminal_use_max"] <= 1 + 1e-6, (s, c)
        assert m["settling_time_s"] is not None and m["settling_time_s"] < 4.0, (s, c)
        assert m["step_time_ms"]["median"] < 50, (s, c)
    # issue 13: the tilt commands of trn no longer alternate in far-moving (metrics.json's
    # chattering; with the slides' thrust cost 4 reversals in 0.6-1.1 s alone, >= 1 per second)
    sc = metrics["scenarios"]["far-moving"]["controllers"]["trn"]["chattering"]
    assert max(sc["sign_changes_per_s"]["phi"], sc["sign_changes_per_s"]["theta"]) < 0.5, sc
    html = (root / "validate" / "report.html").read_text()
    for alt in ("terminal_sets_qv",):
        assert re.search(rf'<img alt="{alt}" src="data:image/png;base64,', html), alt
    assert "C2_returning_zoh" in html and "C2_invariance_zoh" in html       # certificate tables
    assert (root / "validate" / "traces" / "far-moving" / "trn.csv").is_file()
