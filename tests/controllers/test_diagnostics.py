"""Every shipped controller fills the one diagnostics vocabulary at every step."""

import numpy as np
import pytest
import yaml

from quadsyn.controllers import REGISTRY
from quadsyn.controllers.base import DIAGNOSTICS, STATUSES
from quadsyn.models import rigid_body as rb
from quadsyn.models.translational import TranslationalPlant
from quadsyn.models.velocity import VelocityModel
from quadsyn.recipe import load_recipe
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import Lissajous, Steps
from quadsyn.stages.synthesize import synthesize_all
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

CONTROLLERS = [
    {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]},
    {"name": "dyn", "type": "dynamic_compensation", "kinematic": "kin", "K3": [1, 1, 1, 1],
     "K4": [1, 1, 1, 1]},
    {"name": "nmpc", "type": "lyapunov_nmpc", "horizon_s": 1.0, "steps": 20,
     "Q": [2, 2, 2, 10], "R": [0.1] * 4, "u_min": [-3.5, -3.5, -3, -11.5],
     "u_max": [3.5, 3.5, 3, 11.5], "du_max": [0.5, 0.5, 0.5, 2], "lyapunov": {"auxiliary": "dyn"}},
    {"name": "trn", "type": "terminal_region_nmpc", "poles": [[-16, -0.5]] * 3, "delta_s": 0.1,
     "X": [0.066] * 3, "V": [0.033] * 3},
    {"name": "qih", "type": "quasi_infinite_nmpc", "K": "lqr", "delta_s": 0.1},
    {"name": "lmpc", "type": "linear_mpc", "samples": 100},
    {"name": "ofmpc", "type": "offset_free_mpc", "samples": 100},
    {"name": "fsnmpc", "type": "full_state_nmpc", "N": 10},
]


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("diag")
    model = VelocityModel(TRUE_PARAMS, TRUE_DELAY).to_dict()
    (tmp / "model.yaml").write_text(yaml.safe_dump(model))
    (tmp / "recipe.yaml").write_text(yaml.safe_dump({
        "name": "diagnostics", "model": "model.yaml",
        "synthesize": {"controllers": CONTROLLERS}}))
    return synthesize_all(load_recipe(tmp / "recipe.yaml"))


def _plant_and_start(level):
    if level == "velocity":
        return (VelocityModel(TRUE_PARAMS, TRUE_DELAY), np.array([0, 0, 1, 0, 0, 0, 0, 0.0]),
                Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0]))
    if level == "thrust_attitude":
        return TranslationalPlant(), np.array([0.3, -0.2, 0.2, 0, 0, 0]), Steps([0], [[0] * 4])
    return rb.RigidBodyPlant(rb.ME425), np.zeros(12), Steps([0], [[0.5, 0, 0.5, 0]])


def test_the_vocabulary_covers_the_failure_statuses():
    from quadsyn.controllers.base import FAILED_STATUSES
    assert set(FAILED_STATUSES) <= set(STATUSES)
    assert set(DIAGNOSTICS) == {"solve_time_s", "status", "fallback", "iterations"}


@pytest.mark.parametrize("name", [c["name"] for c in CONTROLLERS])
def test_every_step_fills_the_vocabulary(artifacts, name):
    art = artifacts[name]
    ctrl = REGISTRY[art["type"]].build(art)
    plant, x0, ref = _plant_and_start(ctrl.level)
    res = simulate(plant, ctrl, ref, x0, 1.0, 0.01)
    assert len(res.diagnostics) == len(res.control_t) > 1
    for d in res.diagnostics:
        assert d["status"] in STATUSES, d["status"]
        assert isinstance(d["fallback"], bool)
        assert isinstance(d["iterations"], int) and d["iterations"] >= -1
        assert isinstance(d["solve_time_s"], float) and d["solve_time_s"] >= 0.0
    closed_form = art["type"] in ("kinematic", "dynamic_compensation")
    assert all((d["status"] == "closed_form") == closed_form for d in res.diagnostics)
    if closed_form:
        assert all(d["iterations"] == 0 and d["solve_time_s"] == 0.0 for d in res.diagnostics)
    else:                                   # a solve was measured at some step
        assert max(d["solve_time_s"] for d in res.diagnostics) > 0.0
