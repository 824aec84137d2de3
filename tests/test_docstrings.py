"""Every public name of quadsyn (``quadsyn.__all__``) has a numpydoc docstring whose Parameters
section names exactly the signature's parameters (in the style of python-control's
docstrings_test.py)."""

import inspect
import re

import pytest

import quadsyn

SECTION = re.compile(r"^([A-Z][A-Za-z ]+)\n-{3,}\s*$", re.MULTILINE)


def sections(doc: str) -> dict[str, str]:
    """numpydoc section title -> its body."""
    heads = list(SECTION.finditer(doc))
    return {m.group(1).strip(): doc[m.end():heads[i + 1].start() if i + 1 < len(heads) else None]
            for i, m in enumerate(heads)}


def documented_parameters(doc: str) -> list[str]:
    """The names of the Parameters section, in order (``a, b : float`` gives a and b)."""
    body = sections(doc).get("Parameters", "")
    names = []
    for line in body.splitlines():
        if not line.strip() or line.startswith((" ", "\t")):
            continue                                    # a description line
        head = line.split(" : ")[0].strip()
        names += [n.strip() for n in head.split(",") if n.strip()]
    return names


def signature_parameters(obj) -> list[str]:
    """The parameters a caller gives, as they are documented: ``*args``, ``**options``."""
    out = []
    for p in inspect.signature(obj).parameters.values():
        if p.name in ("self", "cls"):
            continue
        prefix = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
        out.append(prefix + p.name)
    return out


def public():
    return [(name, getattr(quadsyn, name)) for name in quadsyn.__all__
            if callable(getattr(quadsyn, name))]


def has_own_init(cls) -> bool:
    """A class whose constructor is written in Python in quadsyn (not an exception's)."""
    return any("__init__" in vars(k) for k in cls.__mro__
               if k.__module__.startswith("quadsyn") and k is not object)


def test_every_name_in_all_exists():
    missing = [n for n in quadsyn.__all__ if not hasattr(quadsyn, n)]
    assert not missing, f"quadsyn.__all__ names {missing}, which quadsyn does not define"
    assert len(set(quadsyn.__all__)) == len(quadsyn.__all__), "quadsyn.__all__ repeats a name"


@pytest.mark.parametrize(("name", "obj"), public(), ids=[n for n, _ in public()])
def test_docstring(name, obj):
    doc = inspect.getdoc(obj)
    assert doc and doc.strip(), f"quadsyn.{name} has no docstring"
    assert len(doc.splitlines()[0]) <= 100, f"quadsyn.{name}: the summary line is too long"
    if inspect.isclass(obj) and not has_own_init(obj):
        return                                          # an exception: its docstring is enough
    documented = documented_parameters(doc)
    expected = signature_parameters(obj)
    missing = [p for p in expected if p not in documented]
    extra = [p for p in documented if p not in expected]
    assert not missing, (f"quadsyn.{name}: parameter(s) {', '.join(missing)} of the signature "
                         "are not documented under Parameters")
    assert not extra, (f"quadsyn.{name}: Parameters documents {', '.join(extra)}, which the "
                       "signature does not have")
    assert documented == expected, (f"quadsyn.{name}: Parameters lists {documented} but the "
                                    f"signature's order is {expected}")
    if not inspect.isclass(obj):
        found = sections(doc)
        for section in ("Returns", "Raises"):
            assert section in found, f"quadsyn.{name}: the docstring has no {section} section"


def test_parser_sees_a_missing_parameter():
    def f(a, b=1, **options):
        """Summary.

        Parameters
        ----------
        a : int
            The first.
        **options
            The rest.
        """
    assert documented_parameters(inspect.getdoc(f)) == ["a", "**options"]
    assert signature_parameters(f) == ["a", "b", "**options"]
