import pytest

from quadsyn.errors import RecipeError
from quadsyn.scenario import ValidateConfig, ValidateContext

S = {"name": "s", "duration_s": 3, "reference": {"type": "setpoint", "position": [0, 0, 0]},
     "initial": {"eta": [0, 0, 0, 0]}, "controllers": ["kin"]}
CTX = ValidateContext(levels={"kin": "velocity"})


def _parse(section):
    return ValidateConfig.parse(section, "validate", CTX)


def test_rank_by_defaults_to_steady_rmse_and_a_scenario_overrides_it():
    v = _parse({"scenarios": [S, {**S, "name": "t", "rank_by": "settling_time_s"},
                              {**S, "name": "u", "rank_by": "rmse.z"}]})
    assert [s.rank_by for s in v.scenarios] == ["steady_rmse.position", "settling_time_s",
                                                "rmse.z"]
    v = _parse({"rank_by": "steady_max_abs_error", "scenarios": [S]})
    assert v.scenarios[0].rank_by == "steady_max_abs_error.position"


@pytest.mark.parametrize("value, message", [
    ("steady_rmsee", r"validate\.scenarios\[0\]\.rank_by.*steady_rmsee.*did you mean "
                     r"'steady_rmse'"),
    ("rmse.w", r"validate\.scenarios\[0\]\.rank_by = rmse\.w: the axis should be one of x, y, "
               r"z, psi, position but is 'w'"),
])
def test_rank_by_refused_at_load(value, message):
    with pytest.raises(RecipeError, match=message):
        _parse({"scenarios": [{**S, "rank_by": value}]})


def test_published_values_name_controllers_of_the_scenario():
    pub = {"source": "paper", "upper_bounds": {"kin": {"steady_max_abs_error.x": 0.6}}}
    v = _parse({"scenarios": [{**S, "published": pub}]})
    assert v.scenarios[0].published["upper_bounds"] == {"kin": {"steady_max_abs_error.x": 0.6}}
    with pytest.raises(RecipeError, match=r"published\.upper_bounds\.dyn: is not a controller"):
        _parse({"scenarios": [{**S, "published": {"source": "p", "upper_bounds": {"dyn": {}}}}]})
