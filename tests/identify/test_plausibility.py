"""An identified model outside a velocity loop's physics says which unit is likely wrong; a
log given twice is refused (it would shrink the standard errors by sqrt(2))."""

import json
import shutil
import warnings

import numpy as np
import pytest
import yaml
from helpers import run_cli

from quadsyn.logs.flightlog import DataWarning
from quadsyn.models.velocity import VelocityModel, diagonal_params
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS, synthetic_flight, to_csv_frame


def _said(m, c, delay=TRUE_DELAY):
    from quadsyn.identify.plausibility import plausibility_warnings
    model = VelocityModel(diagonal_params(m, c), np.asarray(delay, float))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        return plausibility_warnings(model, "the model")


def test_an_m100_like_model_is_plausible():
    assert _said([0.24, 0.23, 0.34, 0.19], [0.90, 0.94, 0.94, 1.05]) == []


@pytest.mark.parametrize("factor,guess", [(10, "are the commands x10?"),
                                          (100, "are the commands x100?")])
def test_commands_scaled_up_name_the_factor(factor, guess):
    c = np.array([0.90, 0.94, 0.94, 1.05]) * factor
    said = _said(np.array([0.24, 0.23, 0.34, 0.19]) * factor, c)
    assert len(said) == 4
    assert said[0].startswith(f"the model: u_l's static gain 1/C is {1 / c[0]:.3g} "
                              "(expected 0.5-2 for a velocity loop")
    assert guess in said[0] and "are the yaw-rate commands" in said[3]


def test_velocities_scaled_up_name_the_factor():
    said = _said([0.12, 0.11, 0.17, 0.19], [0.45, 0.47, 0.47, 1.05])
    assert len(said) == 3 and all("are the velocities x2?" in s for s in said)


def test_a_slow_loop_and_a_loop_without_lag_are_named():
    said = _said([0.24, 6.0, 0.34, 0.0001], [0.90, 1.0, 0.94, 1.05], delay=[0.2, 0.2, 0.2, 0])
    assert len(said) == 2
    assert "u_m's time constant M/C is 6 s" in said[0]
    assert "omega follows its command within" in said[1]


def _recipe(tmp_path, logs, validation=()):
    doc = {"name": "units", "identify": {"logs": list(logs), "disturbance": "none",
                                         "delay_max_s": 0.5}}
    if validation:
        doc["identify"]["validation_logs"] = list(validation)
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(doc))
    return tmp_path / "r.yaml"


def _csv(tmp_path, name, cmd_scale=1.0, seed=5):
    frame = to_csv_frame(synthetic_flight(duration_s=40, seed=seed))
    for c in ("u_l_ref", "u_m_ref", "u_n_ref", "omega_ref"):
        frame[c] *= cmd_scale
    frame.to_csv(tmp_path / name, index=False)
    return name


def test_commands_x10_are_a_warning_in_the_cli_the_metrics_and_the_report(tmp_path):
    r = _recipe(tmp_path, [_csv(tmp_path, "x10.csv", 10.0)])
    code, _, err = run_cli("identify", r, "--out", tmp_path / "id")
    assert code == 0, err
    lines = [s for s in err.splitlines() if "static gain" in s]
    assert len(lines) == 4 and all(s.startswith("warning: the model identified from ")
                                   for s in lines), err
    assert "u_l's static gain 1/C is 0.1" in lines[0] and "are the commands x10?" in lines[0]
    metrics = json.loads((tmp_path / "id" / "metrics.json").read_text())
    assert sum("static gain" in w for w in metrics["warnings"]) == 4
    assert "are the commands x10?" in (tmp_path / "id" / "report.html").read_text()


def test_a_clean_log_identifies_without_a_unit_warning(tmp_path):
    r = _recipe(tmp_path, [_csv(tmp_path, "clean.csv")])
    code, _, err = run_cli("identify", r, "--out", tmp_path / "id")
    assert code == 0, err
    assert "static gain" not in err and "the logged velocity is" not in err, err


@pytest.mark.parametrize("where", ["logs", "validation_logs"])
def test_the_same_log_twice_is_refused_naming_both_entries(tmp_path, where):
    a = _csv(tmp_path, "a.csv")
    shutil.copy(tmp_path / a, tmp_path / "copy.csv")
    r = _recipe(tmp_path, [a, "copy.csv"]) if where == "logs" else \
        _recipe(tmp_path, [a], ["copy.csv"])
    code, _, err = run_cli("identify", r, "--out", tmp_path / "id")
    assert code == 2, err
    second = "identify.logs[1]" if where == "logs" else "identify.validation_logs[0]"
    line = err.strip().splitlines()[-1]
    assert len(err.strip().splitlines()) == 1, err
    assert second in line and "copy.csv" in line and "identify.logs[0]" in line
    assert "a.csv" in line and "sqrt(2)" in line
    assert not (tmp_path / "id").exists()


def test_true_params_are_the_plausible_ones():
    m, c = TRUE_PARAMS[[0, 2, 4, 7]], TRUE_PARAMS[[8, 10, 12, 17]]
    assert _said(m, c) == []
