"""The plant registry: each kind's options, its level and its initial state, parsed strictly."""

import numpy as np
import pytest
import yaml

from quadsyn.errors import QuadsynError, RecipeError
from quadsyn.models import rigid_body as rb
from quadsyn.models import translational as tm
from quadsyn.sim.plants import PLANTS, PlantSource, initial_state, parse_plant


def test_registry_levels():
    assert {k: p.level for k, p in PLANTS.items()} == {
        "model": "velocity", "translational": "thrust_attitude", "rigid_body": "motor"}


def test_initial_states_by_kind():
    np.testing.assert_allclose(initial_state("translational", {"position": [1, 2, 3],
                                                               "velocity": [0, 0, -1]}, "i"),
                               [1, 2, 3, 0, 0, -1])
    np.testing.assert_allclose(initial_state("model", {"eta": [1, 2, 3, 0.5]}, "i"),
                               [1, 2, 3, 0.5, 0, 0, 0, 0])
    x = initial_state("rigid_body", {"position": [2, 0, 1], "yaw_deg": 45,
                                     "attitude": [0.1, -0.2]}, "i")
    expected = rb.hover_state((2, 0, 1), np.pi / 4)      # 45 deg = pi / 4 rad
    expected[3:5] = [0.1, -0.2]
    np.testing.assert_allclose(x, expected)


@pytest.mark.parametrize("kind,value,message", [
    ("translational", {"position": [0, 0, 0], "eta": [0]},
     r"initial: unknown key 'eta'"),
    ("translational", {"position": [0, 0, 0], "velocity": [0, 0]},
     r"initial.velocity has shape \(2,\) but should be \(3,\)"),
    ("translational", {"velocity": [0, 0, 0]}, r"initial: missing required key 'position'"),
    ("rigid_body", {"position": [2, 0, 0], "spin": 1}, r"initial: unknown key 'spin'"),
    ("rigid_body", {"yaw": 0, "yaw_deg": 0}, r"initial: give yaw or yaw_deg, not both"),
    ("rigid_body", {"attitude": [1.6, 0]}, r"initial.attitude should stay within \+-90 degrees"),
    ("model", {"eta": [0, 0, 0]}, r"initial.eta has shape \(3,\) but should be \(4,\)"),
])
def test_bad_initial_states(kind, value, message):
    with pytest.raises(RecipeError, match=message):
        initial_state(kind, value, "initial")


def test_plant_specs_build_their_plants(tmp_path):
    p = parse_plant({"type": "translational", "T_limit": 15.0, "eps_c_deg": 5}, "plant")
    plant = p.make(PlantSource())
    np.testing.assert_allclose(plant.u_max, [15.0, np.radians(5), np.radians(5)])
    p = parse_plant({"type": "rigid_body", "thrust_bias": -0.1}, "plant")
    plant = p.make(PlantSource())
    np.testing.assert_allclose(plant.bias, -0.1 * rb.trim(rb.ME425)[1])
    assert parse_plant("rigid_body", "plant").make(PlantSource()).airframe is rb.ME425
    assert isinstance(parse_plant("translational", "plant").make(PlantSource()),
                      tm.TranslationalPlant)
    with pytest.raises(RecipeError, match="plant: plant 'model' needs a velocity model"):
        parse_plant("model", "plant").make(PlantSource())


@pytest.mark.parametrize("value,message", [
    ({"type": "translational", "T_limit": -1}, r"plant.T_limit should be positive but is -1"),
    ("rigid", r"plant should be one of model, translational, rigid_body but is 'rigid' "
              r"\(did you mean 'rigid_body'\?\)"),
    ({"type": "rigidbody"}, r"plant.type should be one of .* \(did you mean 'rigid_body'\?\)"),
    ({"airframe": "me425"}, r"plant: missing required key 'type'"),
    ({"type": "rigid_body", "input_bias": [0] * 4, "thrust_bias": 0.1},
     r"plant: give input_bias or thrust_bias, not both"),
    ({"type": "rigid_body", "input_bias": [0, 0]},
     r"plant.input_bias has shape \(2,\) but should be \(4,\)"),
    ({"type": "model", "path": "nowhere.yaml"}, r"plant.path: file .*nowhere.yaml does not exist"),
    ({"type": "rigid_body", "airframe": {"base": "me425", "mass": 100}},
     r"plant.airframe: airframe me425\+custom: hover needs u = 8.758929"),
])
def test_bad_plants(value, message):
    with pytest.raises(QuadsynError, match=message):
        parse_plant(value, "plant")


def test_model_plant_path_resolves_against_the_recipe_folder(tmp_path):
    from quadsyn.models.velocity import DIAGONAL, PARAM_NAMES
    doc = {"kind": "velocity", "structure": "diagonal",
           "params": {k: 1.0 if k in DIAGONAL else 0.0
                      for k in PARAM_NAMES},
           "delay_s": {"u_l": 0, "u_m": 0, "u_n": 0, "omega": 0},
           "point_of_interest": {"dx": 0.0, "dy": 0.0}}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(doc))

    class Where:
        base_dir = tmp_path
    model = parse_plant({"type": "model", "path": "m.yaml"}, "plant", Where()).make(PlantSource())
    assert model.params[0] == 1.0
