"""``quadsyn run`` calls a stage up to date only when every file the recipe names for it has the
content it had: logs, validation logs, the recipe's model, a scenario's plant model, reference
CSVs and logs, flown_law logs, and the controllers validate flies. The stages are replaced by
fakes here (what is tested is the decision to run them); one end-to-end run at the end."""

import shutil

import pytest
import yaml
from helpers import ROOT, run_cli

import quadsyn.stages.run as run_mod
from quadsyn.recipe import load_recipe

SHARED = ROOT / "tests" / "hostile" / "corpus" / "_shared"


def _files(tmp_path):
    import pandas as pd
    shutil.copy(SHARED / "model.yaml", tmp_path / "model.yaml")
    shutil.copy(SHARED / "model.yaml", tmp_path / "plant.yaml")
    log = pd.read_csv(SHARED / "flight.csv")
    log.to_csv(tmp_path / "train.csv", index=False)
    log.to_csv(tmp_path / "held.csv", index=False)
    for a in ("x", "y", "z", "psi"):
        log[f"{a}_d"] = log[a]
    log.to_csv(tmp_path / "tracked.csv", index=False)
    log.to_csv(tmp_path / "flown.csv", index=False)
    log.iloc[:300][["t", "x", "y", "z", "psi"]].to_csv(tmp_path / "ref.csv", index=False)


SCENARIOS = [
    {"name": "a", "duration_s": 1, "reference": {"type": "csv", "path": "ref.csv"},
     "initial": {"eta": [0, 0, 1, 0], "mu": [0, 0, 0, 0]},
     "plant": {"type": "model", "path": "plant.yaml"}, "controllers": ["kin"]},
    {"name": "b", "duration_s": 1, "reference": {"type": "log", "path": "tracked.csv"},
     "initial": {"eta": [0, 0, 1, 0], "mu": [0, 0, 0, 0]}, "plant": "model",
     "controllers": ["kin"]},
]
KIN = {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]}
LAW = {"name": "law", "type": "flown_law", "log": {"path": "flown.csv"}}


def _recipe(tmp_path, identify: bool) -> load_recipe:
    doc = {"name": "r", "synthesize": {"controllers": [KIN, LAW]},
           "validate": {"dt": 0.01, "scenarios": SCENARIOS}}
    if identify:
        doc["identify"] = {"logs": ["train.csv"], "validation_logs": ["held.csv"]}
    else:
        doc["model"] = "model.yaml"
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    return load_recipe(tmp_path / "r.yaml")


@pytest.fixture
def fake_stages(monkeypatch):
    """Stages that write one file each and record that they ran."""
    ran = []

    def fake(stage):
        def run(recipe, _arg, out, *rest, **options):
            ran.append(stage)
            out.mkdir(parents=True, exist_ok=True)
            (out / "model.yaml" if stage == "identify" else out / "x.yaml").write_text(stage)
            return out
        return run
    for stage in run_mod.STAGE_NAMES:
        monkeypatch.setattr(run_mod, f"run_{stage}", fake(stage))
    return ran


def _reruns(tmp_path, ran, identify, edit):
    recipe = _recipe(tmp_path, identify)
    out = tmp_path / "out"
    list(run_mod.run_all(recipe, out))
    ran.clear()
    assert all("up to date" in line for line in run_mod.run_all(recipe, out))
    assert ran == []
    edit(tmp_path)
    list(run_mod.run_all(_recipe(tmp_path, identify), out))
    return ran


def _append(name):
    def edit(folder):
        p = folder / name
        if name.endswith(".yaml"):
            doc = yaml.safe_load(p.read_text())
            doc["params"]["p9"] = 0.9
            p.write_text(yaml.safe_dump(doc))
        else:
            lines = p.read_text().splitlines()
            p.write_text("\n".join(lines[:-1]) + "\n")     # one sample less
    return edit


@pytest.mark.parametrize("identify, name, stages", [
    (True, "train.csv", ["identify"]),
    (True, "held.csv", ["identify"]),
    (False, "model.yaml", ["synthesize", "validate"]),
    (False, "plant.yaml", ["validate"]),
    (False, "ref.csv", ["validate"]),
    (False, "tracked.csv", ["validate"]),
    (False, "flown.csv", ["synthesize"]),
])
def test_editing_a_file_the_recipe_names_reruns_the_stage_that_reads_it(
        tmp_path, fake_stages, identify, name, stages):
    _files(tmp_path)
    assert _reruns(tmp_path, fake_stages, identify, _append(name)) == stages


def test_an_edited_controller_makes_synthesize_write_it_again(tmp_path, fake_stages):
    _files(tmp_path)
    ran = _reruns(tmp_path, fake_stages, False,
                  lambda f: (f / "out" / "synthesize" / "x.yaml").write_text("edited"))
    assert ran == ["synthesize"]


def test_every_file_the_parsed_recipe_names_is_found(tmp_path):
    _files(tmp_path)
    from quadsyn.spec import named_files
    recipe = _recipe(tmp_path, identify=True)
    names = {p.name for p in named_files(recipe)}
    assert {"train.csv", "held.csv", "plant.yaml", "ref.csv", "tracked.csv",
            "flown.csv"} <= names


def test_a_spec_with_a_path_field_is_covered_without_naming_it(tmp_path):
    """A new spec holding a resolved Path is hashed with no change to run.py."""
    from dataclasses import dataclass
    from pathlib import Path

    from quadsyn.spec import Spec, internal
    from quadsyn.stages.run import stage_files

    @dataclass(frozen=True)
    class NewThing(Spec):
        resolved: Path | None = internal()
    f = tmp_path / "thing.bin"
    f.write_text("x")
    assert stage_files([NewThing(resolved=f)]) == [f]


def test_run_reruns_validate_after_the_plant_model_is_edited(tmp_path):
    """End to end, the example of the issue: edit plant.yaml, run says validate: wrote."""
    _files(tmp_path)
    doc = {"name": "r", "model": "model.yaml", "synthesize": {"controllers": [KIN]},
           "validate": {"dt": 0.02, "scenarios": [SCENARIOS[0]]}}
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    assert run_cli("-q", "run", "r.yaml", "--out", "o", cwd=tmp_path)[0] == 0
    _append("plant.yaml")(tmp_path)
    code, out, err = run_cli("-q", "run", "r.yaml", "--out", "o", cwd=tmp_path)
    assert code == 0, err
    assert "synthesize: up to date" in out and "validate: wrote" in out, out
