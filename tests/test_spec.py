"""The typed-spec machinery: parse, field checks, defaults, hooks, typed dispatch."""

from dataclasses import FrozenInstanceError, dataclass
from typing import Any, ClassVar

import numpy as np
import pytest

from quadsyn.errors import RecipeError
from quadsyn.spec import (
    Spec,
    choice,
    either,
    flag,
    identifier,
    internal,
    keyed,
    names,
    nested,
    number,
    option,
    optional,
    parse_typed,
    required,
    vector,
    weight,
)


@dataclass(frozen=True)
class Inner(Spec):
    extra_keys: ClassVar = ("type",)
    gain: float = option(number(positive=True), 1.0)


@dataclass(frozen=True, kw_only=True)
class Base(Spec):
    extra_keys: ClassVar = ("type",)
    name: str = required(identifier())
    period_s: float = option(number(positive=True), 0.1)


@dataclass(frozen=True, kw_only=True)
class Child(Base):
    Q: np.ndarray = required(weight(2))
    U: Any = option(either("auto", vector(3)), "auto")
    inner: Inner | None = option(optional(nested(Inner)), None)
    bounds: dict = option(keyed(("x", "y"), vector(2)), {})
    mode: str = option(choice("fast", "slow"), "fast")
    on: bool = option(flag(), False)
    seen: str = internal("")

    def check(self, key, ctx):
        if self.mode == "slow" and self.period_s < 1:
            raise RecipeError(f"{key}.period_s = {self.period_s:g} is below 1 s for mode slow")
        return self.replace(seen=key)


def test_parse_checks_each_field_and_keeps_defaults():
    s = Child.parse({"name": "c", "type": "child", "Q": [1, 2], "U": [1, 2, 3],
                     "inner": {"gain": 3}, "bounds": {"y": [0, 1]}}, "k")
    np.testing.assert_array_equal(s.Q, np.diag([1.0, 2.0]))    # a diagonal given as a list
    assert s.U.tolist() == [1, 2, 3] and s.inner == Inner(3.0) and s.period_s == 0.1
    assert list(s.bounds) == ["y"] and s.bounds["y"].tolist() == [0, 1]
    assert s.seen == "k"                                          # set by the hook
    assert Child.parse({"name": "c", "Q": [1, 1]}, "k").U == "auto"
    with pytest.raises(FrozenInstanceError):
        s.name = "d"


def test_keys_lead_with_name_and_type_and_leave_out_internal_fields():
    assert Child.keys()[:3] == ("name", "type", "period_s")
    assert "seen" not in Child.keys() and "seen" not in Child.parse(
        {"name": "c", "Q": [1, 1]}, "k").given()


@pytest.mark.parametrize("value,message", [
    ({"name": "c", "Q": [1, 1], "perod_s": 1}, r"^k: unknown key 'perod_s' \(did you mean "
                                               r"'period_s'\? expected one of: name, type,"),
    ({"name": "c", "Q": [1, 1], "seen": "x"}, r"^k: unknown key 'seen'"),
    ({"name": "c"}, r"^k: missing required key 'Q'$"),
    ([1, 2], r"^k should be a mapping but is list$"),
    ({"name": "c", "Q": [[1, 0], [0]]}, r"^k\.Q should be a list of equal-length rows but its "
                                        r"rows have lengths \[2, 1\]$"),
    ({"name": "c", "Q": "abc"}, r"^k\.Q should be a number or a list of numbers but is 'abc'$"),
    ({"name": "c", "Q": [[1, 2], [3, 4]]}, r"^k\.Q should be symmetric$"),
    ({"name": "c", "Q": [1, 1], "U": "manual"}, r"^k\.U should be 'auto' or a value but is "
                                                r"'manual'$"),
    ({"name": "c", "Q": [1, 1], "inner": {"gain": 0}}, r"^k\.inner\.gain should be positive "
                                                       r"but is 0$"),
    ({"name": "c", "Q": [1, 1], "bounds": {"z": [0, 1]}}, r"^k\.bounds: unknown key 'z'"),
    ({"name": "c", "Q": [1, 1], "mode": "fats"}, r"^k\.mode should be one of fast, slow but is "
                                                 r"'fats' \(did you mean 'fast'\?\)$"),
    ({"name": "c", "Q": [1, 1], "on": 1}, r"^k\.on should be true or false but is 1$"),
    ({"name": "c", "Q": [1, 1], "mode": "slow"}, r"^k\.period_s = 0\.1 is below 1 s for mode "
                                                 r"slow$"),
    ({"name": "../c", "Q": [1, 1]}, r"^k\.name should be a name of 1-64"),
])
def test_errors_name_the_key_path(value, message):
    with pytest.raises(RecipeError, match=message):
        Child.parse(value, "k")


def test_names_and_typed_dispatch():
    assert names()(["a", "b"], "k") == ("a", "b")
    with pytest.raises(RecipeError, match=r"k\[1\] should be a name"):
        names()(["a", 3], "k")
    registry = {"inner": Inner, "child": Child}
    assert parse_typed(registry, "inner", "p") == Inner()      # a bare type name
    with pytest.raises(RecipeError, match=r"^p\.type should be one of inner, child but is 'chil' "
                                          r"\(did you mean 'child'\?\)$"):
        parse_typed(registry, {"type": "chil"}, "p")
    with pytest.raises(RecipeError, match=r"^p: missing required key 'type'"):
        parse_typed(registry, {"name": "c"}, "p")
