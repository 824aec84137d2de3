"""Artifacts read back are checked, not trusted: physically impossible models, a model file of
another content than the controller was synthesized on, a model_source outside any model file,
a certificate its own artifact does not bear out, integers beyond a float. validate and export
refuse them with exit 2 and one line naming the file; synthesize refuses such a model.yaml."""

import re
import shutil

import pytest
import yaml
from helpers import ROOT, run_cli

from quadsyn.errors import ModelError

CORPUS = ROOT / "tests" / "hostile" / "corpus"
KIN = yaml.safe_load((CORPUS / "_shared" / "ctrl" / "kin.yaml").read_text())
MODEL = yaml.safe_load((CORPUS / "_shared" / "model.yaml").read_text())
RECIPE = (CORPUS / "controller-missing-K1" / "r.yaml").read_text()


def _setup(tmp_path, edit=None, edit_model=None):
    doc = yaml.safe_load(yaml.safe_dump(KIN))
    if edit:
        edit(doc)
    shutil.copy(CORPUS / "_shared" / "model.yaml", tmp_path / "model.yaml")
    if edit_model:
        model = yaml.safe_load(yaml.safe_dump(MODEL))
        edit_model(model)
        (tmp_path / "model.yaml").write_text(yaml.safe_dump(model, sort_keys=False))
    shutil.copy(CORPUS / "_shared" / "model.yaml", tmp_path / "design.yaml")
    (tmp_path / "ctrl").mkdir()
    (tmp_path / "ctrl" / "kin.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    (tmp_path / "r.yaml").write_text(RECIPE.replace("../_shared/model.yaml", "design.yaml"))


def _param(name, value):
    return lambda c: c["model"]["params"].__setitem__(name, value)


def _check(name, **kw):
    return lambda c: c["certificate"]["checks"][name].update(kw)


TAMPERED = [
    ("negative-inertia", _param("p1", -0.155), None,
     r"kin\.yaml: model: params\.p1 should be positive \(an inertia term"),
    ("zero-inertia", _param("p8", 0.0), None,
     r"kin\.yaml: model: the inertia matrix M of eq\. 20 is singular: params\.p8 is 0"),
    ("negative-drag", _param("p13", -0.5), None,
     r"kin\.yaml: model: params\.p13 should be non-negative \(a drag term"),
    ("p9-1e308", _param("p9", 1e308), None,
     r"kin\.yaml: model: params\.p9 should be at most 10000 in magnitude"),
    ("offset-1e12", _param("p2", -1e12), None, r"kin\.yaml: model: params\.p2 should be at most"),
    ("model-file-edited", None, lambda m: m["params"].update(p9=0.9),
     r"kin\.yaml: was synthesized on a model file of another content than .*model\.yaml has "
     r"now"),
    ("sha-edited", lambda c: c["model_source"].update(sha256="0" * 64), None,
     r"kin\.yaml: was synthesized on a model file of another content than .*model\.yaml"),
    ("embedded-model-edited", _param("p11", 0.9), None,
     r"kin\.yaml: model is not the model of .*model\.yaml it names in model_source"),
    ("source-etc-passwd", lambda c: c["model_source"].update(path="/etc/passwd"), None,
     r"kin\.yaml: model_source\.path should name the model \.yaml .* but is '/etc/passwd'"),
    ("source-no-sha", lambda c: c["model_source"].pop("sha256"), None,
     r"kin\.yaml: model_source: missing required key 'sha256'"),
    ("check-passed-with-negative-margin", _check("K1_positive_definite", margin=-1.0), None,
     r"kin\.yaml: certificate\.checks\.K1_positive_definite\.passed is true but its margin "
     r"-1\.0 gives false"),
    ("certificate-failed-flipped", lambda c: c["certificate"].update(passed=False), None,
     r"kin\.yaml: certificate\.passed is false but its checks give true"),
    ("gain-edited-margin-kept", lambda c: c.update(K1=[0.5, 1, 1, 1]), None,
     r"kin\.yaml: certificate\.checks\.K1_positive_definite\.margin is 1\.0 but the artifact's "
     r"own values give 0\.5"),
    ("check-removed", lambda c: c["certificate"]["checks"].pop("K2_positive_definite"), None,
     r"kin\.yaml: certificate\.checks\.K2_positive_definite is missing"),
    ("negative-gain", lambda c: c.update(K2=[2, -2, 2, 10]), None,
     r"kin\.yaml: K2 should be positive"),
    ("gain-400-digits", lambda c: c.update(K1=[int("9" * 400), 1, 1, 1]), None,
     r"kin\.yaml: K1\[0\] should be a finite number but is an integer of about 400 digits"),
]


@pytest.mark.parametrize("case, edit, edit_model, match", TAMPERED, ids=[t[0] for t in TAMPERED])
def test_a_tampered_controller_is_refused_when_read(tmp_path, case, edit, edit_model, match):
    from quadsyn.controllers.artifact import read_controller
    from quadsyn.errors import RecipeError
    _setup(tmp_path, edit, edit_model)
    with pytest.raises(RecipeError, match=match):
        read_controller(tmp_path / "ctrl" / "kin.yaml")


CLI = ["negative-inertia", "p9-1e308", "model-file-edited", "source-etc-passwd",
       "gain-edited-margin-kept", "gain-400-digits"]


@pytest.mark.parametrize("command", ["validate", "export"])
@pytest.mark.parametrize("case", CLI)
def test_a_tampered_controller_is_refused_by_validate_and_export(tmp_path, case, command):
    _, edit, edit_model, match = next(t for t in TAMPERED if t[0] == case)
    _setup(tmp_path, edit, edit_model)
    args = (["validate", "r.yaml", "--controllers", "ctrl", "--out", "v"]
            if command == "validate" else ["export", "ctrl/kin.yaml", "--out", "o"])
    code, out, err = run_cli(*args, cwd=tmp_path)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert re.search(match, lines[0]), lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ctrl", "design.yaml", "model.yaml",
                                                          "r.yaml"]


def test_the_untampered_controller_is_read(tmp_path):
    from quadsyn.controllers.artifact import read_controller
    _setup(tmp_path)
    assert read_controller(tmp_path / "ctrl" / "kin.yaml")["name"] == "kin"


def _model_doc(**params):
    doc = yaml.safe_load(yaml.safe_dump(MODEL))
    doc["params"].update(params)
    return doc


@pytest.mark.parametrize("doc, match", [
    (_model_doc(p3=-0.1), r"m\.yaml: params\.p3 should be positive \(an inertia term"),
    (_model_doc(p18=-1.0), r"m\.yaml: params\.p18 should be non-negative \(a drag term"),
    (_model_doc(p9=1e308), r"m\.yaml: params\.p9 should be at most 10000 in magnitude"),
    (_model_doc(p9=int("1" * 400)), r"m\.yaml: params\.p9 should be a finite number but is an "
                                    r"integer of about 400 digits"),
    ({**_model_doc(), "stderr": {"p1": -0.01}}, r"m\.yaml: stderr\.p1 should be non-negative"),
    ({**_model_doc(), "stderr_delay_s": {"u_l": -1.0}},
     r"m\.yaml: stderr_delay_s\.u_l should be non-negative"),
])
def test_a_physically_impossible_model_file_is_refused(tmp_path, doc, match):
    from quadsyn.models.model_file import read_model_file
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(ModelError, match=match):
        read_model_file(tmp_path / "m.yaml")


@pytest.mark.parametrize("params, match", [
    ({"p5": -0.319}, r"params\.p5 should be positive"),
    ({"p9": 1e308}, r"params\.p9 should be at most 10000"),
])
def test_synthesize_refuses_a_physically_impossible_model(tmp_path, params, match):
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(_model_doc(**params)))
    (tmp_path / "r.yaml").write_text(RECIPE.replace("../_shared/model.yaml", "model.yaml"))
    code, _, err = run_cli("synthesize", "r.yaml", "--out", "s", cwd=tmp_path)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "model.yaml" in err and re.search(match, err), err
    assert not (tmp_path / "s").exists()


def test_export_never_writes_c_with_a_non_finite_constant(tmp_path, monkeypatch):
    """Whatever reaches the C writer, a NaN in a C file is refused (the spec refuses it first
    in the artifact; this is the writer's own guard)."""
    import quadsyn.export.baseline as eb
    from quadsyn.errors import RecipeError
    from quadsyn.export import export_controller
    _setup(tmp_path)
    real = eb.export_baseline

    def nan_gain(artifact, controller, folder):
        info = real(artifact, controller, folder)
        c = next(folder.glob("*.c"))
        c.write_text(c.read_text() + "\nstatic const double K1_0 = nan;\n")
        return info
    monkeypatch.setattr(eb, "export_baseline", nan_gain)
    with pytest.raises(RecipeError, match=r"kin\.yaml: its C step would hold a non-finite "
                                          r"constant"):
        export_controller(tmp_path / "ctrl" / "kin.yaml", tmp_path / "o")
    assert not (tmp_path / "o").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def _seal_by_hand(doc: dict) -> str:
    """The seal computed here, independently of quadsyn.spec: canonical JSON (sorted keys, no
    spaces) of the file's mapping without the seal and without model_source.path."""
    import hashlib
    import json
    body = {k: v for k, v in doc.items() if k != "content_sha256"}
    if "model_source" in body:
        body["model_source"] = {k: v for k, v in body["model_source"].items() if k != "path"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def test_the_seal_is_the_digest_of_the_content_as_written():
    assert KIN["content_sha256"] == _seal_by_hand(KIN)


@pytest.fixture(scope="module")
def lmpc_file(tmp_path_factory):
    """A linear MPC artifact (terminal sets, certificate by LP and sampling) as synthesize
    writes it: sealed, then through YAML."""
    from quadsyn.artifacts import write_yaml
    from quadsyn.controllers import synthesize_entry
    from quadsyn.controllers.artifact import FORMAT, seal
    art = synthesize_entry({"name": "lmpc", "type": "linear_mpc"}, "synthesize.controllers[0]")
    art["format"] = FORMAT
    path = tmp_path_factory.mktemp("lmpc") / "lmpc.yaml"
    write_yaml(path, seal(art))
    return path


def _edit_terminal_set(c):
    c["subsystems"]["x"]["terminal_set"]["b"][0] *= 1.5        # a larger "invariant" set


def _edit_weight(c):
    c["subsystems"]["z"]["Q"][0][0] = 0.5 * c["subsystems"]["z"]["Q"][0][0]


@pytest.mark.parametrize("edit", [_edit_terminal_set, _edit_weight],
                         ids=["terminal-set", "weight"])
def test_an_edited_mpc_artifact_is_refused_though_its_margins_still_agree(lmpc_file, tmp_path,
                                                                           edit):
    """A linear MPC's certificate is not recomputed on read (an LP per facet); the seal says
    its values are no longer those it was computed on: refused, never shown as passed."""
    from quadsyn.controllers.artifact import read_controller
    from quadsyn.errors import RecipeError
    doc = yaml.safe_load(lmpc_file.read_text())
    assert doc["content_sha256"] == _seal_by_hand(doc)
    assert read_controller(lmpc_file)["certificate"]["passed"]
    edit(doc)
    bad = tmp_path / "lmpc.yaml"
    bad.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(RecipeError, match=rf"^{re.escape(str(bad))}: its content is not what it "
                       r"was synthesized with \(content_sha256 [0-9a-f]{12}\.\.\., the "
                       r"content's [0-9a-f]{12}\.\.\.\): edited after synthesis, so its "
                       r"certificate cannot be trusted; synthesize again$"):
        read_controller(bad)
