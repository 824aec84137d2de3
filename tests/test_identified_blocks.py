"""A plant that asks for an identified disturbance or sensing block is checked at load time
against the model.yaml the recipe names, or the identify section it runs (not at validate)."""

import shutil

import pytest
import yaml
from helpers import ROOT

from quadsyn.errors import RecipeError
from quadsyn.recipe import load_recipe

SHARED = ROOT / "tests" / "hostile" / "corpus" / "_shared"
SCENARIO = {"name": "s", "duration_s": 2, "plant": {"type": "model"},
            "reference": {"type": "setpoint", "position": [0, 0, 1], "yaw": 0},
            "initial": {"eta": [0, 0, 1, 0]}, "controllers": ["kin"]}


def _recipe(tmp_path, plant, **top):
    r = {"name": "r", **top,
         "synthesize": {"controllers": [{"name": "kin", "type": "kinematic", "K1": [1] * 4,
                                         "K2": [1] * 4}]},
         "validate": {"dt": 0.01, "scenarios": [{**SCENARIO, "plant": plant}]}}
    path = tmp_path / "r.yaml"
    path.write_text(yaml.safe_dump(r, sort_keys=False))
    return path


@pytest.fixture
def model_without(tmp_path):
    shutil.copy(SHARED / "model.yaml", tmp_path / "model.yaml")
    return "model.yaml"


def test_a_model_without_the_block_is_refused_at_load(tmp_path, model_without):
    path = _recipe(tmp_path, {"type": "model", "disturbance": "identified"},
                   model=model_without)
    with pytest.raises(RecipeError, match=r"r\.yaml: validate\.scenarios\[0\]\.plant\."
                                          r"disturbance: identified, but .*model\.yaml has no "
                                          r"disturbance block"):
        load_recipe(path)


def test_the_plants_own_model_path_is_checked(tmp_path, model_without):
    path = _recipe(tmp_path, {"type": "model", "path": model_without, "sensing": "identified"})
    with pytest.raises(RecipeError, match=r"plant\.sensing: identified, but .* has no sensing "
                                          r"block \(identify with disturbance: spectral\)"):
        load_recipe(path)


def test_an_identify_section_that_writes_no_block_is_refused(tmp_path):
    log = tmp_path / "flight.csv"
    shutil.copy(SHARED / "flight.csv", log)
    for ident, name in (({"disturbance": "none"}, "disturbance"),
                        ({"disturbance": "gauss_markov"}, "sensing")):
        path = _recipe(tmp_path, {"type": "model", name: "identified"},
                       identify={"logs": ["flight.csv"], **ident})
        with pytest.raises(RecipeError, match=rf"plant\.{name}: identified, but "
                                              r"identify\.disturbance is '"):
            load_recipe(path)


def test_a_model_with_the_block_loads(tmp_path):
    doc = yaml.safe_load((SHARED / "model.yaml").read_text())
    doc["disturbance"] = {"method": "gauss_markov", "sample_step_s": 0.01, "axes": {}}
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(doc))
    path = _recipe(tmp_path, {"type": "model", "disturbance": "identified"}, model="model.yaml")
    assert load_recipe(path).validate.scenarios[0].plant.disturbance == "identified"
