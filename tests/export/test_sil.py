"""Software in the loop (``implementation: c``): validate flies the exported C step through
ctypes in the same closed loop as the Python step, the trajectories agree to 1e-9, metrics and
report say which flew, a family without an export is refused, and a sweep's workers fly the C
library they received by content.

The C libraries are built once per session (the recipe's kin, dyn and lmpc; an NMPC compile
takes minutes on a loaded machine, so the NMPC is measured by benchmarks, not here)."""

import json
import shutil

import numpy as np
import pytest
import yaml
from helpers import run_cli

from quadsyn.models.velocity import DIAGONAL_PAIRS, PARAM_NAMES
from quadsyn.recipe import load_recipe
from quadsyn.stages.fly import flights, fly
from quadsyn.stages.synthesize import run_synthesize
from quadsyn.stages.validate import run_validate

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")

M, C, DELAY = [0.24, 0.23, 0.34, 0.19], [0.90, 0.94, 0.94, 1.05], 0.08
LISSAJOUS = {"type": "lissajous", "x": [3, 0.4, 3], "y": [3, 0.8, 0], "z": [1.5, 0.2, 8],
             "psi": 0}


def _scenario(name, impl, controllers, **kw):
    s = {"name": name, "duration_s": 3.0, "reference": LISSAJOUS,
         "initial": {"eta": [0, 0, 1, 0], "mu": [0, 0, 0, 0]}, "controllers": controllers,
         **kw}
    return dict(s, implementation=impl) if impl else s


def write_project(folder, scenarios):
    params = {k: 0.0 for k in PARAM_NAMES}
    params.update({m: v for (m, _), v in zip(DIAGONAL_PAIRS, M)})
    params.update({c: v for (_, c), v in zip(DIAGONAL_PAIRS, C)})
    (folder / "model.yaml").write_text(yaml.safe_dump({
        "kind": "velocity", "structure": "diagonal", "params": params,
        "delay_s": {"u_l": DELAY, "u_m": DELAY, "u_n": DELAY, "omega": DELAY},
        "point_of_interest": {"dx": 0.0, "dy": 0.0}}))
    (folder / "recipe.yaml").write_text(yaml.safe_dump({
        "name": "sil", "model": "model.yaml",
        "synthesize": {"controllers": [
            {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]},
            {"name": "dyn", "type": "dynamic_compensation", "kinematic": "kin",
             "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1]},
            {"name": "lmpc", "type": "linear_mpc", "airframe": "me425", "Ts": 0.2, "N": 20},
            {"name": "ofmpc", "type": "offset_free_mpc", "airframe": "me425", "Ts": 0.2,
             "N": 10, "observer": {"type": "pole_placement", "poles": [0.5, 0.6, 0.7]}}]},
        "validate": {"dt": 0.01, "scenarios": scenarios}}))
    return folder / "recipe.yaml"


MPC_SCENARIO = {"duration_s": 3.0, "plant": "rigid_body",
                "initial": {"position": [2, 2, 2], "yaw_deg": 45},
                "reference": {"type": "setpoint", "position": [0, 0, 0], "yaw": 0}}
SCENARIOS = [_scenario("py", None, ["kin", "dyn"]), _scenario("c", "c", ["kin", "dyn"]),
             dict(MPC_SCENARIO, name="mpc-py", controllers=["lmpc"]),
             dict(MPC_SCENARIO, name="mpc-c", controllers=["lmpc"], implementation="c")]


@pytest.fixture(scope="session")
def project(tmp_path_factory):
    """The recipe synthesized, and its C libraries compiled once (``flights``)."""
    folder = tmp_path_factory.mktemp("sil")
    recipe = load_recipe(write_project(folder, SCENARIOS))
    synth = run_synthesize(recipe, None, folder / "out" / "synthesize")
    from quadsyn.stages.validate import load_controllers
    arts = load_controllers(recipe, synth, None)
    return folder, recipe, synth, flights(recipe, arts)


@pytest.mark.parametrize("py, c, name", [("py", "c", "kin"), ("py", "c", "dyn"),
                                         ("mpc-py", "mpc-c", "lmpc")])
def test_c_trajectory_equals_python(project, py, c, name):
    _, _, _, content = project
    rp, mp, _ = fly(content[py], name)
    rc, mc, _ = fly(content[c], name)
    assert (mp["implementation"], mc["implementation"]) == ("python", "c")
    assert rc.X.shape == rp.X.shape and rc.X.shape[0] == 301
    diff = float(np.max(np.abs(rc.X - rp.X)))
    print(f"{name}: max |X_C - X_Python| = {diff:.3g}")
    assert diff <= 1e-9
    assert np.max(np.abs(rc.control_u - rp.control_u)) <= 1e-9
    assert np.ptp(rp.X, axis=0).max() > 0.3             # the loop moved: not a trivial run
    assert content[c].c_libraries[name].data[:4] == b"\x7fELF"


def test_validate_reports_the_implementation_and_sweeps_fly_c_on_workers(project, tmp_path):
    """One validate with a 2-draw sweep on 2 local workers (which receive the C library in the
    sweep's content): metrics, report, and the C draws equal to the Python ones."""
    folder, recipe, synth, _ = project
    target = run_validate(recipe, synth, tmp_path / "validate", runs=2, workers=2)
    metrics = json.loads((target / "metrics.json").read_text())
    impl = {s: {n: m["implementation"] for n, m in e["controllers"].items()}
            for s, e in metrics["scenarios"].items()}
    assert impl == {"py": {"kin": "python", "dyn": "python"},
                    "c": {"kin": "c", "dyn": "c"},
                    "mpc-py": {"lmpc": "python"}, "mpc-c": {"lmpc": "c"}}
    py, c = metrics["scenarios"]["py"], metrics["scenarios"]["c"]
    assert py["flight_plan"] != c["flight_plan"]            # not "differs only in the plant"
    for n in ("kin", "dyn"):
        assert c["controllers"][n]["rmse"] == pytest.approx(py["controllers"][n]["rmse"],
                                                            abs=1e-9)
    page = (target / "report.html").read_text()
    assert page.count("Flown: the exported C step") == 2
    assert "Flown: the Python controller step (kin, dyn)" in page
    for n in ("kin", "dyn"):                # the nominal plant: both draws are the nominal run
        c_sweep, py_sweep = (metrics["scenarios"][k]["controllers"][n]["sweep"]
                             for k in ("c", "py"))
        assert c_sweep["runs"] == py_sweep["runs"] == 2
        assert json.dumps(c_sweep, sort_keys=True) == json.dumps(py_sweep, sort_keys=True)


def test_a_family_without_export_is_refused(project, tmp_path):
    folder, _, synth, _ = project
    bad = tmp_path / "p"
    bad.mkdir()
    shutil.copy(folder / "model.yaml", bad / "model.yaml")
    recipe = write_project(bad, [dict(MPC_SCENARIO, name="of", controllers=["ofmpc"],
                                      implementation="c")])
    code, _, err = run_cli("validate", recipe, "--controllers", synth, "--out",
                           tmp_path / "v")
    assert code == 2, err
    assert err.count("\n") <= 2 and "Traceback" not in err
    assert "validate.scenarios[0].implementation: c: controller ofmpc: type " \
           "'offset_free_mpc' has no C export" in err
    assert not (tmp_path / "v").exists()


def test_a_worker_installs_the_library_from_its_bytes(project, tmp_path, monkeypatch):
    """A machine whose cache lacks the library (a Dask worker) writes it from the bytes the
    flight carries, under the same digest, and flies the same trajectory."""
    from quadsyn.export.sil import installed, library_path
    _, _, _, content = project
    lib = content["c"].c_libraries["dyn"]
    monkeypatch.setenv("QUADSYN_CACHE", str(tmp_path / "cache"))
    assert not library_path(lib).exists()
    rc, _, _ = fly(content["c"], "dyn")
    path = installed(lib)
    assert path.parent == tmp_path / "cache" / "sil" and path.read_bytes() == lib.data
    assert lib.sha256[:32] in path.name
    rp, _, _ = fly(content["py"], "dyn")
    assert np.max(np.abs(rc.X - rp.X)) <= 1e-9
