import json
import re

import pytest
import yaml
from helpers import ROOT, run_cli

MODEL_RECIPE = """name: r
model: {model}
synthesize:
  controllers:
{controllers}
"""


NMPC = ("    - {{name: n, type: lyapunov_nmpc, horizon_s: 1.0, steps: 20, Q: [1, 1, 1, 1], "
        "R: [0.1, 0.1, 0.1, 0.1], {extra}}}")


@pytest.fixture(scope="module")
def quickstart_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("qs")
    code, stdout, err = run_cli("run", ROOT / "recipes" / "quickstart.yaml", "--out", out)
    assert code == 0, err
    return out


def test_run_writes_every_stage(quickstart_run):
    out = quickstart_run
    kin = yaml.safe_load((out / "synthesize" / "kin.yaml").read_text())
    assert kin["level"] == "velocity" and kin["certificate"]["passed"]
    assert kin["certificate"]["checks"]["K2_positive_definite"]["margin"] == 2.0
    m = json.loads((out / "validate" / "metrics.json").read_text())
    run = m["scenarios"]["lissajous"]["controllers"]
    assert set(run) == {"kin", "dyn"}
    for c in run.values():
        assert set(c["rmse"]) == {"x", "y", "z", "psi", "position"}
        assert {"mean", "median", "p95", "max"} <= set(c["step_time_ms"])
        # the baselines ask for 1/30 s and the simulator samples them at exactly that period
        assert c["control_period_s"]["requested"] == pytest.approx(1 / 30)
        assert c["control_period_s"]["actual"] == pytest.approx(1 / 30, rel=1e-9)
    # with delay compensation, dynamic compensation beats the kinematic law in steady state
    for a in ("x", "y"):
        assert run["dyn"]["steady_max_abs_error"][a] < run["kin"]["steady_max_abs_error"][a]
    assert (out / "validate" / "traces" / "lissajous" / "dyn.csv").is_file()
    page = (out / "validate" / "report.html").read_text()
    # per scenario: errors, commands, path, step-time CDF
    assert page.count("data:image/png") == 4 * len(m["scenarios"])
    # the verdict ranks by the steady-state RMSE: dyn, although its whole-run RMSE is larger
    assert run["dyn"]["rmse"]["position"] > run["kin"]["rmse"]["position"]
    assert "lissajous: <b>dyn</b> wins on steady-state RMSE of position" in page
    assert m["scenarios"]["lissajous"]["rank_by"] == "steady_rmse.position"
    assert m["provenance"]["recipe"] == "quickstart"
    # the chattering of every controller's commands, in metrics.json and in the report
    for c in run.values():
        assert set(c["chattering"]["sign_changes_per_s"]) == {"u_l_ref", "u_m_ref", "u_n_ref",
                                                              "omega_ref"}
    assert "Chattering of the commands" in page and "reversals omega_ref" in page


@pytest.fixture
def model_file(quickstart_run):
    return quickstart_run / "identify" / "model.yaml"


def _recipe(tmp_path, model, controllers):
    p = tmp_path / "r.yaml"
    p.write_text(MODEL_RECIPE.format(model=model, controllers=controllers))
    return p


@pytest.mark.parametrize("controllers,message", [
    ("    - {name: k, type: kinematic, K1: [1, 1, 0, 1], K2: [2, 2, 2, 10]}",
     r"synthesize.controllers\[0\].K1 should be positive definite .* \[1.0, 1.0, 0.0, 1.0\]"),
    ("    - {name: k, type: kinematic, K1: [1, 1, 1], K2: [2, 2, 2, 10]}",
     r"synthesize.controllers\[0\].K1 has shape \(3,\) but should be \(4,\)"),
    ("    - {name: d, type: dynamic_compensation, kinematic: nope, K3: [1,1,1,1], K4: [1,1,1,1]}",
     r"synthesize.controllers\[0\].kinematic: 'nope' is not a kinematic controller"),
    ("    - {name: k, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10], gain: 3}",
     r"synthesize.controllers\[0\]: unknown key 'gain'"),
    ("    - {name: k, type: warp_drive}", r"synthesize.controllers\[0\].type should be one of"),
    (NMPC.format(extra="u_min: [-1, -1, 2, -1], u_max: [1, 1, 1, 1]"),
     r"synthesize.controllers\[0\]: u_min\[2\] = 2 is not below u_max\[2\] = 1"),
    (NMPC.format(extra="u_min: [-1, -1, -1, -1], u_max: [1, 1, 1, 1], du_max: [0.5, 0, 0.5, 1]"),
     r"synthesize.controllers\[0\].du_max should be positive .* \[0.5, 0.0, 0.5, 1.0\]"),
    (NMPC.format(extra="u_min: [-1, -1, -1, -1], u_max: [1, 1, 1, 1], period_s: 2.0"),
     r"synthesize.controllers\[0\].horizon_s = 1 is shorter than one control period "
     r"\(period_s = 2\)"),
    (NMPC.format(extra="u_min: [-1, -1, -1, -1], u_max: [1, 1, 1, 1], lyapunov: {auxiliary: k}"),
     r"lyapunov.auxiliary: 'k' is not a dynamic_compensation controller"),
])
def test_bad_controller_recipes_exit_2(tmp_path, model_file, controllers, message):
    code, _, err = run_cli("synthesize", _recipe(tmp_path, model_file, controllers),
                           "--out", tmp_path / "s")
    assert code == 2, err
    assert re.search(message, err), err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "s").exists()


def test_velocity_controller_without_model_refused(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_text("name: nomodel\nsynthesize:\n  controllers:\n"
                 "    - {name: k, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}\n")
    code, _, err = run_cli("synthesize", p, "--out", tmp_path / "s", cwd=tmp_path)
    assert code == 2 and "needs a model" in err


def test_singular_model_refused(tmp_path, model_file):
    d = yaml.safe_load(model_file.read_text())
    d["params"]["p5"] = 0.0
    bad = tmp_path / "bad_model.yaml"
    bad.write_text(yaml.safe_dump(d))
    p = _recipe(tmp_path, bad, "    - {name: k, type: kinematic, K1: [1,1,1,1], K2: [2,2,2,10]}")
    code, _, err = run_cli("synthesize", p, "--out", tmp_path / "s")
    assert code == 2 and "bad_model.yaml: the inertia matrix M of eq. 20 is singular" in err


def test_validate_without_synthesis_refused(tmp_path):
    recipe = (ROOT / "recipes" / "quickstart.yaml").read_text()
    p = tmp_path / "quickstart.yaml"
    p.write_text(recipe.replace("../data/", str(ROOT / "data") + "/"))
    code, _, err = run_cli("validate", p, "--controllers", tmp_path / "none")
    assert code == 2 and "controller 'dyn' has not been synthesized" in err


def test_scenario_naming_unknown_controller(tmp_path, model_file):
    p = tmp_path / "r.yaml"
    p.write_text(MODEL_RECIPE.format(model=model_file, controllers=(
        "    - {name: k, type: kinematic, K1: [1,1,1,1], K2: [2,2,2,10]}"))
        + "validate:\n  scenarios:\n    - {name: s, duration_s: 5, reference: {type: setpoint, "
          "position: [0, 0, 1]}, initial: {eta: [0, 0, 0, 0]}, controllers: [k, ghost]}\n")
    code, _, err = run_cli("validate", p)
    assert code == 2 and "'ghost' is not a controller of synthesize.controllers" in err


def test_run_skips_up_to_date_stages_and_reruns_changed_ones(tmp_path):
    recipe = (ROOT / "recipes" / "quickstart.yaml").read_text()
    recipe = recipe.replace("../data/", str(ROOT / "data") + "/").replace("duration_s: 30",
                                                                         "duration_s: 4")
    p = tmp_path / "q.yaml"
    p.write_text(recipe)
    out = tmp_path / "run"
    code, stdout, err = run_cli("run", p, "--out", out)
    assert code == 0, err
    assert stdout.count("wrote") == 3
    code, stdout, _ = run_cli("run", p, "--out", out)
    assert stdout.count("up to date") == 3
    p.write_text(recipe.replace("duration_s: 4", "duration_s: 3"))   # only validate changes
    code, stdout, _ = run_cli("run", p, "--out", out)
    assert "identify: up to date" in stdout and "synthesize: up to date" in stdout
    assert "validate: wrote" in stdout
    code, stdout, _ = run_cli("run", p, "--out", out, "--force")
    assert stdout.count("wrote") == 3
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["quadsyn_run"] == 1 and set(manifest) == {"quadsyn_run", "stages"}
    assert set(manifest["stages"]) == {"identify", "synthesize", "validate"}
    assert "model.yaml" in manifest["stages"]["identify"]["outputs"]


# -- paths inside artifacts are relative to the folder of the artifact --------------------------
TIMING_KEYS = ("step_time_ms",)      # wall-clock figures: the only keys two runs may differ in


def _small_quickstart(folder):
    """The quickstart (no output-error refinement), 4 s scenarios, its first scenario's plant
    reading the identified disturbance from the model.yaml the controllers were synthesized on
    (model_source.path)."""
    doc = yaml.safe_load((ROOT / "recipes" / "quickstart.yaml").read_text())
    doc.pop("simulate_log")
    doc["identify"]["logs"] = [str(ROOT / "data" / "quickstart_flight.csv")]
    doc["identify"]["refine"] = "none"                 # faster; paths are what is tested
    for s in doc["validate"]["scenarios"]:
        s["duration_s"] = 4
    doc["validate"]["scenarios"][0]["plant"] = {"type": "model", "disturbance": "identified"}
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "q.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _untimed(doc):
    if isinstance(doc, dict):
        return {k: _untimed(v) for k, v in doc.items() if k not in TIMING_KEYS}
    if isinstance(doc, list):
        return [_untimed(v) for v in doc]
    return doc


@pytest.fixture(scope="module")
def sibling_runs(tmp_path_factory):
    """The small quickstart run twice, into the sibling run folders a/ and b/."""
    root = tmp_path_factory.mktemp("siblings")
    recipe = _small_quickstart(root / "recipes")
    for name in ("a", "b"):
        code, _, err = run_cli("run", recipe, "--out", root / "runs" / name)
        assert code == 0, err
    return recipe, root / "runs" / "a", root / "runs" / "b"


def test_two_runs_into_different_folders_write_the_same_artifacts(sibling_runs):
    import os
    recipe, a, b = sibling_runs
    files = sorted(str(p.relative_to(a)) for p in a.rglob("*") if p.is_file())
    assert files == sorted(str(p.relative_to(b)) for p in b.rglob("*") if p.is_file())
    timed = {"validate/metrics.json", "identify/report.html", "validate/report.html",
             "manifest.json"}
    assert {"identify/model.yaml", "identify/metrics.json", "synthesize/kin.yaml",
            "synthesize/dyn.yaml", "validate/traces/lissajous/dyn.csv"} <= set(files) - timed
    for f in set(files) - timed:
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
    ma, mb = (json.loads((d / "validate" / "metrics.json").read_text()) for d in (a, b))
    assert _untimed(ma) == _untimed(mb)
    # the manifest: same input digests; same outputs but for the files that hold timings
    man_a, man_b = (json.loads((d / "manifest.json").read_text())["stages"] for d in (a, b))
    for stage in ("identify", "synthesize", "validate"):
        assert man_a[stage]["inputs"] == man_b[stage]["inputs"], stage
        same = {k: v for k, v in man_a[stage]["outputs"].items() if f"{stage}/{k}" not in timed}
        assert same == {k: man_b[stage]["outputs"][k] for k in same} and len(same) >= 2
    # no artifact names its run folder, and each path is the relative one, computed here apart
    for f in files:
        assert str(a) not in (a / f).read_text(errors="replace"), f
    log = os.path.realpath(ROOT / "data" / "quickstart_flight.csv")
    model = yaml.safe_load((a / "identify" / "model.yaml").read_text())
    rel = os.path.relpath(log, os.path.realpath(a / "identify"))
    assert model["sources"][0]["path"] == rel
    ident = json.loads((a / "identify" / "metrics.json").read_text())
    for part in ("train", "validation"):           # per-log blocks, keyed by the log's name
        assert [k.split("[")[0] for k in ident[part]["logs"]] == [rel], ident[part]["logs"]
    kin = yaml.safe_load((a / "synthesize" / "kin.yaml").read_text())
    assert kin["model_source"]["path"] == "../identify/model.yaml"
    prov = ma["provenance"]
    assert prov["recipe_path"] == os.path.relpath(os.path.realpath(recipe),
                                                  os.path.realpath(a / "validate"))
    assert prov["models"][0]["path"] == "../identify/model.yaml"
    assert prov["logs"] == [{"path": os.path.relpath(log, os.path.realpath(a / "validate")),
                             "sha256": model["sources"][0]["sha256"]}]


def test_validate_finds_the_model_of_a_moved_run_folder(sibling_runs, tmp_path):
    import shutil
    recipe, a, _ = sibling_runs
    run = tmp_path / "first" / "run"
    shutil.copytree(a / "identify", run / "identify")
    code, _, err = run_cli("synthesize", recipe, "--out", run / "synthesize")
    assert code == 0, err
    moved = tmp_path / "elsewhere" / "deeper" / "run"
    moved.parent.mkdir(parents=True)
    shutil.move(run, moved)                         # the old location no longer exists
    code, _, err = run_cli("validate", recipe, "--controllers", moved / "synthesize",
                           "--out", moved / "validate")
    assert code == 0, err
    m = json.loads((moved / "validate" / "metrics.json").read_text())
    assert m["provenance"]["models"][0]["path"] == "../identify/model.yaml"
    assert m["provenance"]["logs"][0]["sha256"] == yaml.safe_load(
        (moved / "identify" / "model.yaml").read_text())["sources"][0]["sha256"]
    # the same flights as the run validated where it was written (timings apart)
    here = json.loads((a / "validate" / "metrics.json").read_text())
    assert _untimed(m["scenarios"]) == _untimed(here["scenarios"])

    # synthesize moved without the identify folder beside it: the model is missing, said so
    alone = tmp_path / "alone"
    shutil.copytree(moved / "synthesize", alone)
    code, _, err = run_cli("validate", recipe, "--controllers", alone, "--out",
                           tmp_path / "v")
    assert code == 2
    assert re.search(r"validate\.scenarios\[0\]\.plant: needs the model\.yaml controller kin "
                     r"was synthesized from \(.*identify/model\.yaml; its model_source\.path\), "
                     r"which does not exist", err), err
    assert not (tmp_path / "v").exists()

    # an artifact of an older quadsyn, with an absolute model_source.path, is still read
    model = moved / "identify" / "model.yaml"
    for name in ("kin", "dyn"):
        f = moved / "synthesize" / f"{name}.yaml"
        doc = yaml.safe_load(f.read_text())
        doc["model_source"]["path"] = str(model)
        f.write_text(yaml.safe_dump(doc, sort_keys=False))
    code, _, err = run_cli("validate", recipe, "--controllers", moved / "synthesize",
                           "--out", moved / "validate-old")
    assert code == 0, err
    old = json.loads((moved / "validate-old" / "metrics.json").read_text())
    assert _untimed(old["scenarios"]) == _untimed(m["scenarios"])
    assert old["provenance"]["models"][0]["path"] == "../identify/model.yaml"

