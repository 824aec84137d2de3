"""The value checks of quadsyn.checks: broadcasting, message style, closest-name hints."""

import numpy as np
import pytest

from quadsyn.checks import (
    check_choice,
    check_keys,
    check_name_map,
    check_vector,
    closest_hint,
    short,
)
from quadsyn.errors import RecipeError
from quadsyn.sim.perturbations import WindSpec
from quadsyn.spec import vector


def test_a_plain_number_broadcasts_to_the_vector_length():
    assert check_vector(2.5, "k", 4).tolist() == [2.5] * 4
    assert check_vector(1, "k").tolist() == [1.0]                 # free length: a vector of one
    assert vector(3, positive=True)(0.5, "k").tolist() == [0.5] * 3


def test_wind_sigma_as_a_number_equals_the_list_of_one():
    number = WindSpec.parse({"sigma_mps": 1.0}, "plant.wind")
    listed = WindSpec.parse({"sigma_mps": [1.0]}, "plant.wind")
    np.testing.assert_array_equal(number.sigma_mps, listed.sigma_mps)
    rng = [np.random.default_rng(0), np.random.default_rng(0)]
    np.testing.assert_array_equal(number.sample(50, 0.01, rng[0]),
                                  WindSpec.parse({"sigma_mps": [1.0, 1.0, 1.0]}, "w")
                                  .sample(50, 0.01, rng[1]))
    assert WindSpec.parse({"mean_mps": 3}, "w").mean.tolist() == pytest.approx([3.0, 0.0, 0.0])


@pytest.mark.parametrize("value,n,kw,message", [
    (-1.0, 4, {"positive": True}, r"^k should be positive but is \[-1\.0, -1\.0, -1\.0, -1\.0\]$"),
    (float("nan"), 2, {}, r"^k should be finite but is \[nan, nan\]$"),
    ([1.0, 2.0], 3, {}, r"^k has shape \(2,\) but should be \(3,\)$"),
    ("1.0", 3, {}, r"^k should be a number or a list of numbers but is '1\.0'$"),
    (True, 3, {}, r"^k should be a number or a list of numbers but is True$"),
    ([[1.0]], None, {}, r"^k has shape \(1, 1\) but should be \(n,\)$"),
])
def test_what_a_vector_still_refuses(value, n, kw, message):
    with pytest.raises(RecipeError, match=message):
        check_vector(value, "k", n, **kw)


def test_wind_refuses_two_sigmas_and_a_negative_number():
    with pytest.raises(RecipeError, match=r"^w\.sigma_mps has 2 values but should have 1 or 3"):
        WindSpec.parse({"sigma_mps": [1.0, 2.0]}, "w")
    with pytest.raises(RecipeError, match=r"^w\.sigma_mps should be non-negative but is \[-1\.0\]"):
        WindSpec.parse({"sigma_mps": -1.0}, "w")


def test_names_are_quoted_repr_style_with_the_closest_hint():
    assert short("abc") == "'abc'" and short(3) == "3" and short("x" * 100).endswith("...")
    assert closest_hint("perod_s", ["period_s", "name"]) == "did you mean 'period_s'?"
    assert closest_hint("zzz", ["period_s"]) == "" and closest_hint(3, ["3"]) == ""
    with pytest.raises(RecipeError, match=r"^k should be one of fast, slow but is 'fats' "
                                          r"\(did you mean 'fast'\?\)$"):
        check_choice("fats", "k", ("fast", "slow"))
    with pytest.raises(RecipeError, match=r"^k: unknown key 'perod_s' \(did you mean "
                                          r"'period_s'\? expected one of: name, period_s\)$"):
        check_keys({"perod_s": 1}, "k", ("name", "period_s"))
    with pytest.raises(RecipeError, match=r"^k: missing required key 'name'$"):
        check_keys({}, "k", ("name",), ("name",))
    with pytest.raises(RecipeError, match=r"^k should map canonical names to names in the file "
                                          r"but is \{'t': 3\}$"):
        check_name_map({"t": 3}, "k")
