"""A controller artifact names the recipe entry it was synthesized from (``recipe_entry``):
validate refuses one synthesized from another recipe's entry of the same name and type, or
built on an earlier controller whose entry changed (issue 20, item 3)."""

import shutil

import pytest
import yaml
from helpers import ROOT

from quadsyn.controllers.artifact import seal
from quadsyn.errors import RecipeError
from quadsyn.recipe import load_recipe
from quadsyn.spec import digest
from quadsyn.stages.synthesize import entry_digests, run_synthesize
from quadsyn.stages.validate import load_controllers

SHARED = ROOT / "tests" / "hostile" / "corpus" / "_shared"
KIN = {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]}
DYN = {"name": "dyn", "type": "dynamic_compensation", "kinematic": "kin",
       "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1]}
SCENARIO = {"name": "s", "duration_s": 1,
            "reference": {"type": "lissajous", "x": [1, 0.4, 0], "y": [1, 0.8, 0],
                          "z": [0.5, 0.2, 1], "psi": 0},
            "initial": {"eta": [0, 0, 1, 0], "mu": [0, 0, 0, 0]}, "plant": "model"}


def _recipe(folder, name="r", kin=KIN, dyn=DYN, flown=("kin", "dyn")):
    doc = {"name": "r", "model": "model.yaml",
           "synthesize": {"controllers": [kin, dyn]},
           "validate": {"dt": 0.01, "scenarios": [{**SCENARIO, "controllers": list(flown)}]}}
    (folder / f"{name}.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    return load_recipe(folder / f"{name}.yaml")


@pytest.fixture(scope="module")
def synthesized(tmp_path_factory):
    folder = tmp_path_factory.mktemp("entry")
    shutil.copy(SHARED / "model.yaml", folder / "model.yaml")
    recipe = _recipe(folder)
    return folder, recipe, run_synthesize(recipe, out=folder / "ctrl")


def test_the_artifact_records_its_entry_and_what_it_used(synthesized):
    folder, recipe, ctrl = synthesized
    dyn = yaml.safe_load((ctrl / "dyn.yaml").read_text())
    kin = yaml.safe_load((ctrl / "kin.yaml").read_text())
    assert dyn["recipe_entry"]["uses"] == ["kin"] and "uses" not in kin["recipe_entry"]
    # the digest of kin by hand: its name, type, parsed spec and nothing used
    spec = recipe.controller("kin").spec
    assert kin["recipe_entry"]["sha256"] == digest(
        {"name": "kin", "type": "kinematic", "spec": spec, "uses": {}})
    assert dyn["recipe_entry"]["sha256"] == entry_digests(recipe, {"dyn": ("kin",)})["dyn"]
    assert set(load_controllers(recipe, ctrl, None)) == {"kin", "dyn"}


def test_the_same_entry_written_differently_is_the_same_entry(synthesized):
    folder, _, ctrl = synthesized
    # key order and 2.0 for 2 do not change what was synthesized
    kin = {"K2": [2.0, 2, 2, 10], "type": "kinematic", "name": "kin", "K1": [1, 1, 1, 1]}
    assert set(load_controllers(_recipe(folder, "same", kin=kin), ctrl, None)) == {"kin", "dyn"}


def test_another_recipes_entry_of_the_same_name_is_refused(synthesized):
    folder, _, ctrl = synthesized
    other = _recipe(folder, "other", dyn={**DYN, "K4": [2, 2, 2, 2]})
    with pytest.raises(RecipeError, match=r"dyn\.yaml: was synthesized from a different entry "
                                          r"than .*other\.yaml synthesize\.controllers\[1\]"):
        load_controllers(other, ctrl, None)


def test_a_controller_built_on_a_changed_entry_is_refused(synthesized):
    folder, _, ctrl = synthesized
    # only dyn is flown; its own entry is unchanged but the kin it was built on is not
    other = _recipe(folder, "kin2", kin={**KIN, "K2": [2, 2, 2, 9]}, flown=("dyn",))
    with pytest.raises(RecipeError, match=r"dyn\.yaml: .*it was built on kin\)"):
        load_controllers(other, ctrl, None)


def test_an_artifact_without_its_entry_is_refused(synthesized, tmp_path):
    folder, recipe, ctrl = synthesized
    shutil.copytree(ctrl, tmp_path / "ctrl")
    doc = yaml.safe_load((tmp_path / "ctrl" / "kin.yaml").read_text())
    doc.pop("recipe_entry")
    (tmp_path / "ctrl" / "kin.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(RecipeError, match=r"kin\.yaml: its content is not what it was "
                                          r"synthesized with"):        # the seal says it first
        load_controllers(recipe, tmp_path / "ctrl", None)
    (tmp_path / "ctrl" / "kin.yaml").write_text(yaml.safe_dump(seal(doc)))   # sealed again
    with pytest.raises(RecipeError, match=r"kin\.yaml: has no recipe_entry"):
        load_controllers(recipe, tmp_path / "ctrl", None)
