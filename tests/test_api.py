"""The Python API (quadsyn.api): the stages as functions that take paths or DataFrames, return
typed objects, and raise QuadsynError subclasses (never SystemExit)."""

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers import ROOT

import quadsyn

CSV = ROOT / "data" / "quickstart_flight.csv"
FAST = {"delay": "none", "refine": "none", "disturbance": "none"}


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    """identify() on the shipped CSV log, kept in a folder."""
    out = tmp_path_factory.mktemp("api") / "identify"
    return quadsyn.identify_model(str(CSV), out=out, **FAST)


def test_identify_from_a_path(fitted):
    assert isinstance(fitted, quadsyn.Identification)
    assert fitted.out is not None and (fitted.out / "model.yaml").is_file()
    assert sorted(fitted.params) == sorted(fitted.stderr) == sorted(
        ["p1", "p3", "p5", "p8", "p9", "p11", "p13", "p18"])
    assert all(v > 0 and np.isfinite(v) for v in fitted.stderr.values())
    assert fitted.metrics["validation"]["rmse"].keys() == {"u_l", "u_m", "u_n", "omega"}
    np.testing.assert_array_equal(fitted.model.params,
                                  quadsyn.read_model(fitted.out).params)
    assert "Identification(diagonal, 8 parameters" in repr(fitted)


def test_identify_from_a_dataframe_with_other_column_names(fitted):
    """A DataFrame is read as its CSV would be (its columns= mapping too); nothing is kept
    without out."""
    frame = pd.read_csv(CSV).rename(columns={"vx": "velocity_x"})
    fit = quadsyn.identify_model([frame], columns={"vx": "velocity_x"}, **FAST)
    assert fit.out is None
    np.testing.assert_allclose(fit.model.params, fitted.model.params, rtol=1e-9, atol=1e-12)


def test_identify_refuses_bad_input_with_quadsyn_errors(tmp_path):
    with pytest.raises(quadsyn.RecipeError, match="needs logs"):
        quadsyn.identify_model()
    with pytest.raises(quadsyn.LogError, match=r"logs\[0\] should be a log path"):
        quadsyn.identify_model([42])
    with pytest.raises(quadsyn.RecipeError, match=r"identify_model\(\): identify.holdout"):
        quadsyn.identify_model(CSV, holdout=0.95)
    with pytest.raises(quadsyn.RecipeError, match="does not exist"):
        quadsyn.identify_model(tmp_path / "missing.csv")


def test_synthesize_read_controller_and_fly_one_step(fitted, tmp_path):
    recipe = {"name": "api", "model": str(fitted.out / "model.yaml"),
              "synthesize": {"controllers": [{"name": "kin", "type": "kinematic",
                                              "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]}]},
              "validate": {"dt": 0.01, "scenarios": [
                  {"name": "hover", "duration_s": 2, "plant": "model", "controllers": ["kin"],
                   "reference": {"type": "setpoint", "position": [1, 0, 1], "yaw": 0},
                   "initial": {"eta": [0, 0, 1, 0], "mu": [0, 0, 0, 0]}}]}}
    path = tmp_path / "api.yaml"
    path.write_text(yaml.safe_dump(recipe))
    rec = quadsyn.load_recipe(str(path))
    assert rec.name == "api" and [c.name for c in rec.controllers] == ["kin"]
    folder = quadsyn.synthesize(rec, out=tmp_path / "synthesize")
    ctrl = quadsyn.read_controller(folder / "kin.yaml")
    assert ctrl.level == "velocity" and callable(ctrl)
    ctrl.reset()
    u = ctrl(0.0, np.array([0, 0, 1, 0, 0, 0, 0, 0.0]), rec.validate.scenarios[0].reference.make())
    assert np.asarray(u).shape == (4,) and np.all(np.isfinite(u)) and u[0] > 0
    out, metrics = quadsyn.validate(path, controllers=folder, out=tmp_path / "validate",
                                    backend="serial")
    assert out == tmp_path / "validate"
    assert metrics == quadsyn.read_metrics(out) == quadsyn.read_metrics(out / "metrics.json")
    rmse = metrics["scenarios"]["hover"]["controllers"]["kin"]["rmse"]
    assert np.isfinite(rmse["position"]) and rmse["position"] > 0


def test_readers_raise_quadsyn_errors(tmp_path):
    with pytest.raises(quadsyn.ModelError):
        quadsyn.read_model(tmp_path / "model.yaml")
    with pytest.raises(quadsyn.QuadsynError, match="no such metrics file"):
        quadsyn.read_metrics(tmp_path)
    with pytest.raises(quadsyn.RecipeError, match="no such controller file"):
        quadsyn.read_controller(tmp_path / "kin.yaml")
    (tmp_path / "x.yaml").write_text("type: nothing\n")
    with pytest.raises(quadsyn.RecipeError, match="type should be one of"):
        quadsyn.read_controller(tmp_path / "x.yaml")
    (tmp_path / "m.json").write_text("[1, 2]")
    with pytest.raises(quadsyn.QuadsynError, match="JSON mapping"):
        quadsyn.read_metrics(tmp_path / "m.json")
    with pytest.raises(quadsyn.RecipeError, match="backend should be one of"):
        quadsyn.validate(ROOT / "recipes" / "quickstart.yaml", backend="cluster")
    with pytest.raises(quadsyn.RecipeError):
        quadsyn.export_controller(tmp_path / "kin.yaml", tmp_path / "c")


def test_api_names_leave_the_subpackages_alone():
    """The API's identify_model and export_controller do not shadow the quadsyn.identify and
    quadsyn.export subpackages (importing those keeps the API as it was)."""
    import quadsyn.export.baseline as baseline
    import quadsyn.identify.fit as fit

    assert quadsyn.identify.fit is fit and quadsyn.export.baseline is baseline
    assert quadsyn.identify_model is quadsyn.api.identify_model
    assert quadsyn.export_controller is quadsyn.api.export_controller
    assert "identify" not in quadsyn.__all__ and "export" not in quadsyn.__all__
