"""Every public function of quadsyn that takes ``**options`` refuses an unknown keyword, with a
message naming it (and the closest valid one), before it does any work."""

import inspect

import pytest

import quadsyn


def takes_options():
    out = []
    for name in quadsyn.__all__:
        obj = getattr(quadsyn, name)
        if callable(obj) and not inspect.isclass(obj) and any(
                p.kind is p.VAR_KEYWORD for p in inspect.signature(obj).parameters.values()):
            out.append((name, obj))
    return out


def placeholders(obj) -> dict:
    """A value for every required parameter (never used: the options are checked first)."""
    return {p.name: "no-such-file.yaml" for p in inspect.signature(obj).parameters.values()
            if p.default is p.empty and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}


def test_some_function_takes_options():
    assert "identify_model" in [n for n, _ in takes_options()]


@pytest.mark.parametrize(("name", "obj"), takes_options(), ids=[n for n, _ in takes_options()])
def test_unknown_keyword_is_refused(name, obj):
    with pytest.raises(TypeError, match="no_such_option") as info:
        obj(**placeholders(obj), no_such_option=1)
    assert isinstance(info.value, quadsyn.QuadsynError)
    assert name in str(info.value)


def test_closest_option_is_named():
    with pytest.raises(quadsyn.OptionError, match=r"'refin'.*did you mean 'refine'"):
        quadsyn.identify_model("no-such-file.csv", refin="none")
    with pytest.raises(quadsyn.RecipeError, match="filter_lambda"):
        quadsyn.identify_model("no-such-file.csv", filter_lamda=2.0)
