import pytest

from quadsyn.controllers import REGISTRY, LoadContext
from quadsyn.errors import RecipeError


@pytest.mark.parametrize("ctype", sorted(REGISTRY))
def test_every_controller_type_rejects_unknown_keys(ctype):
    family = REGISTRY[ctype]
    spec = {"name": "c", "type": ctype, "no_such_key": 1}
    with pytest.raises(RecipeError, match=r"ctl: unknown key 'no_such_key'"):
        family.spec.parse(spec, "ctl", LoadContext())


def test_unknown_key_names_the_closest_valid_one():
    entry = {"name": "k", "type": "kinematic", "K1": [1] * 4, "K2": [1] * 4, "perod_s": 0.1}
    with pytest.raises(RecipeError, match=r"c: unknown key 'perod_s' \(did you mean 'period_s'\?"):
        REGISTRY["kinematic"].spec.parse(entry, "c", LoadContext())


def test_registry_holds_every_family_of_the_design():
    assert {"kinematic", "dynamic_compensation", "lyapunov_nmpc", "terminal_region_nmpc",
            "quasi_infinite_nmpc", "linear_mpc", "offset_free_mpc",
            "full_state_nmpc"} <= set(REGISTRY)
    levels = {REGISTRY[t].level for t in REGISTRY}
    assert levels == {"velocity", "thrust_attitude", "motor"}


@pytest.mark.parametrize("ctype", sorted(REGISTRY))
def test_every_family_declares_a_spec_and_builds_from_its_artifact_alone(ctype):
    import inspect

    from quadsyn.spec import Spec
    family = REGISTRY[ctype]
    assert issubclass(family.spec, Spec)
    assert list(inspect.signature(family.build).parameters) == ["artifact"]
    assert len(inspect.signature(family.synthesize).parameters) == 2     # (spec, ctx)
