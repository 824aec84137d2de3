"""A synthesized controller YAML read back is input: its family's artifact spec checks it, and
validate and export refuse a tampered file with exit 2 and one line naming the file and key."""

import shutil

import pytest
import yaml
from helpers import ROOT, run_cli

from quadsyn.controllers import REGISTRY
from quadsyn.controllers.artifact import FORMAT, artifact_family, parse_artifact
from quadsyn.errors import RecipeError

CORPUS = ROOT / "tests" / "hostile" / "corpus"
KIN = yaml.safe_load((CORPUS / "_shared" / "ctrl" / "kin.yaml").read_text())
RECIPE = (CORPUS / "controller-missing-K1" / "r.yaml").read_text()


def _parse(doc):
    return parse_artifact(artifact_family(doc, "kin.yaml"), doc, "kin.yaml")


def test_the_committed_artifact_parses_and_keeps_its_values():
    spec = _parse(dict(KIN))
    assert spec.name == "kin" and spec.type == "kinematic" and spec.format == 1
    assert spec.K1 == KIN["K1"] and spec.period_s == pytest.approx(KIN["period_s"])


@pytest.mark.parametrize("edit, match", [
    (lambda c: c.update(K1=[float("nan"), 1, 1, 1]),
     r"^kin\.yaml: K1 should be finite but is \[nan, 1\.0"),
    (lambda c: c.pop("model"), r"^kin\.yaml: missing required key 'model'"),
    (lambda c: c.update(K11=1), r"^kin\.yaml: unknown key 'K11' \(did you mean 'K1'\?"),
    (lambda c: c.update(level="motor"), r"^kin\.yaml: level is 'motor' but a kinematic"),
    (lambda c: c.update(format=FORMAT + 1), rf"^kin\.yaml: format is {FORMAT + 1} but this "
                                            rf"quadsyn reads .* format {FORMAT} at most"),
    (lambda c: c.update(type="kinematc"), r"^kin\.yaml: type should be one of .* \(did you "
                                          r"mean 'kinematic'\?\)"),
    (lambda c: c["certificate"].update(margin=float("inf")),
     r"^kin\.yaml: certificate\.margin should be a finite number"),
    (lambda c: c.update(period_s=20.0), r"^kin\.yaml: period_s should be at most 10"),
])
def test_a_tampered_artifact_is_refused_naming_the_key(edit, match):
    doc = yaml.safe_load(yaml.safe_dump(KIN))
    edit(doc)
    with pytest.raises(RecipeError, match=match):
        _parse(doc)


def test_every_family_declares_its_artifact_and_period():
    for t, family in REGISTRY.items():
        assert family.artifact is not None and callable(family.period), t


def _tampered(tmp_path, edit):
    doc = yaml.safe_load(yaml.safe_dump(KIN))
    edit(doc)
    shutil.copy(CORPUS / "_shared" / "model.yaml", tmp_path / "model.yaml")
    (tmp_path / "ctrl").mkdir()
    (tmp_path / "ctrl" / "kin.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    (tmp_path / "r.yaml").write_text(RECIPE.replace("../_shared/model.yaml", "model.yaml"))


@pytest.mark.parametrize("edit, key", [
    (lambda c: c.update(K2=[2, "x", 2, 10]), r"kin\.yaml: K2\[1\] should be a number"),
    (lambda c: c["K1"].__setitem__(0, float("nan")), r"kin\.yaml: K1 should be finite"),
    (lambda c: c.pop("delay_compensation"), r"missing required key 'delay_compensation'"),
])
@pytest.mark.parametrize("command", ["validate", "export"])
def test_validate_and_export_exit_2_naming_file_and_key(tmp_path, edit, key, command):
    _tampered(tmp_path, edit)
    args = (["validate", "r.yaml", "--controllers", "ctrl", "--out", "v"]
            if command == "validate" else ["export", "ctrl/kin.yaml", "--out", "o"])
    code, out, err = run_cli(*args, cwd=tmp_path)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert "kin.yaml" in lines[0] and __import__("re").search(key, lines[0]), lines[0]
    assert not (tmp_path / ("v" if command == "validate" else "o")).exists()
