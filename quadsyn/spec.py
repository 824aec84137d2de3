"""Typed recipe specs: frozen dataclasses parsed from YAML mappings when the recipe is loaded.

Every recipe element that has options (a controller family, a plant, a reference, an initial
state, ...) declares a spec class::

    @dataclass(frozen=True)
    class KinematicSpec(Spec):
        name: str = required(name_check)
        K1: np.ndarray = required(lambda v, k: check_vector(v, k, 4, positive=True))
        period_s: float = option(lambda v, k: check_float(v, k, positive=True), 1 / 30)

``KinematicSpec.parse(mapping, key, ctx)`` checks that ``mapping`` is a mapping, refuses unknown
keys (naming the closest valid one), reports missing required keys, runs each field's check on
its value with the key path ``<key>.<field>``, and finally calls the spec's ``check(key, ctx)``
hook for rules that join several fields or other recipe elements (cross-references). Errors are
:class:`~quadsyn.errors.RecipeError` with one line naming the key path.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any, ClassVar

import numpy as np

from .errors import RecipeError

Check = Callable[[Any, str], Any]
_REQUIRED = dataclasses.MISSING


def required(check: Check, doc: str = "") -> Any:
    """A field that the recipe must give; ``check(value, key)`` returns the clean value."""
    return dataclasses.field(metadata={"check": check, "doc": doc})


def option(check: Check, default: Any, doc: str = "") -> Any:
    """A field with a default (used as given, not passed through ``check``)."""
    if isinstance(default, (list, dict, set)):
        return dataclasses.field(default_factory=lambda: type(default)(default),
                                 metadata={"check": check, "doc": doc})
    if isinstance(default, np.ndarray):
        return dataclasses.field(default_factory=default.copy,
                                 metadata={"check": check, "doc": doc})
    return dataclasses.field(default=default, metadata={"check": check, "doc": doc})


def unknown_key(key: str, name: Any, allowed: Iterable[str]) -> RecipeError:
    """The error for an unknown key, naming the closest allowed one."""
    allowed = list(allowed)
    close = difflib.get_close_matches(str(name), allowed, n=1, cutoff=0.6)
    hint = f"did you mean '{close[0]}'? " if close else ""
    return RecipeError(f"{key}: unknown key '{short(name)}' ({hint}expected one of: "
                       f"{', '.join(allowed)})")


def subkey(key: str, name: str) -> str:
    """The key path of ``name`` inside ``key``: ``key.name``, or ``file: name`` for a key that
    names a file (ending in ':')."""
    return f"{key} {name}" if key.endswith(":") else f"{key}.{name}"


def short(value: Any, limit: int = 60) -> str:
    """``repr`` of a value cut to one short line (error messages never quote long values)."""
    text = repr(value) if not isinstance(value, str) else value
    text = text.replace("\n", " ")
    return text if len(text) <= limit else text[:limit - 3] + "..."


def check_mapping_keys(mapping: Any, key: str, allowed: Iterable[str],
                       required_keys: Iterable[str] = ()) -> dict:
    """``mapping`` as a dict after refusing unknown keys (with a suggestion) and missing ones."""
    if not isinstance(mapping, Mapping):
        raise RecipeError(f"{key} should be a mapping but is {type(mapping).__name__}")
    allowed = list(allowed)
    for k in mapping:
        if k not in allowed:
            raise unknown_key(key, k, allowed)
    for k in required_keys:
        if k not in mapping:
            raise RecipeError(f"{key}: missing required key '{k}'")
    return dict(mapping)


@dataclasses.dataclass(frozen=True)
class Spec:
    """Base of every recipe spec: ``parse`` builds one from a mapping, checked field by field."""

    extra_keys: ClassVar[tuple[str, ...]] = ()   # keys accepted but not stored (e.g. ``type``)

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        names = [f.name for f in dataclasses.fields(cls) if not f.metadata.get("internal")]
        lead = names[:1] if names[:1] == ["name"] else []      # name, type, then the options
        return tuple(lead) + tuple(cls.extra_keys) + tuple(names[len(lead):])

    @classmethod
    def parse(cls, value: Any, key: str, ctx: Any = None):
        fields = [f for f in dataclasses.fields(cls) if not f.metadata.get("internal")]
        need = [f.name for f in fields
                if f.default is _REQUIRED and f.default_factory is _REQUIRED]
        mapping = check_mapping_keys(value, key.removesuffix(":"), cls.keys(), need)
        kwargs = {f.name: f.metadata["check"](mapping[f.name], subkey(key, f.name))
                  for f in fields if f.name in mapping}
        spec = cls(**kwargs)
        checked = spec.check(key, ctx)
        return spec if checked is None else checked

    def check(self, key: str, ctx: Any) -> Spec | None:
        """Rules across fields or recipe elements; may return a spec with resolved defaults."""
        return None

    def replace(self, **changes) -> Spec:
        return dataclasses.replace(self, **changes)

    def given(self) -> dict:
        """The spec as a plain mapping of field name -> value."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if not f.metadata.get("internal")}


@dataclasses.dataclass(frozen=True)
class TypedSpec(Spec):
    """Base of a spec picked by its mapping's ``type`` (a controller family, a plant, a
    reference): ``type`` is accepted, not stored; the registry that picked the class checked it
    (:func:`parse_typed`). Every class of a ``type`` registry derives from it."""

    extra_keys: ClassVar[tuple[str, ...]] = ("type",)


# -- field checks, named for what they accept (each wraps a validator of quadsyn.checks) -------
def number(**kw) -> Check:
    """A finite float; ``positive=True`` / ``nonnegative=True`` as in ``check_float``."""
    from .checks import check_float
    return lambda v, k: check_float(v, k, **kw)


def integer(**kw) -> Check:
    from .checks import check_int
    return lambda v, k: check_int(v, k, **kw)


def vector(n: int | None = None, **kw) -> Check:
    """A finite float vector of length ``n`` (a scalar is broadcast)."""
    from .checks import check_vector
    return lambda v, k: check_vector(v, k, n, **kw)


def matrix(shape: tuple[int, int]) -> Check:
    from .checks import check_matrix
    return lambda v, k: check_matrix(v, k, shape)


def weight(n: int, **kw) -> Check:
    """A weight: a diagonal (list of n) or a symmetric n x n matrix."""
    from .checks import check_weight
    return lambda v, k: check_weight(v, k, n, **kw)


def choice(*choices: str) -> Check:
    from .checks import check_choice
    return lambda v, k: check_choice(v, k, choices)


def flag() -> Check:
    def check(v, k):
        if not isinstance(v, bool):
            raise RecipeError(f"{k} should be true or false but is {short(v)}")
        return v
    return check


def identifier() -> Check:
    """A user-chosen name (it reaches file and solver names): see ``check_name``."""
    from .checks import check_name
    return check_name


def text() -> Check:
    """A string (a path, a label); not empty."""
    def check(v, k):
        if not isinstance(v, str) or not v:
            raise RecipeError(f"{k} should be a non-empty string but is {short(v)}")
        return v
    return check


def either(literal: str, check: Check) -> Check:
    """``literal`` (e.g. ``'auto'``) or a value accepted by ``check``."""
    def either_check(v, k):
        if isinstance(v, str):
            if v != literal:
                raise RecipeError(f"{k} should be '{literal}' or a value but is {short(v)}")
            return v
        return check(v, k)
    return either_check


def optional(check: Check) -> Check:
    """``None`` (YAML ``null``) or a value accepted by ``check``."""
    return lambda v, k: None if v is None else check(v, k)


def nested(spec: type[Spec]) -> Check:
    """A mapping parsed into the spec class ``spec`` (its cross-element hook sees no context)."""
    return lambda v, k: spec.parse(v, k)


def names() -> Check:
    """A non-empty list of user-chosen names, each checked by ``check_name``."""
    from .checks import check_name

    def check(v, k):
        if not isinstance(v, list) or not v:
            raise RecipeError(f"{k} should be a non-empty list of names but is {short(v)}")
        return tuple(check_name(x, f"{k}[{i}]") for i, x in enumerate(v))
    return check


def keyed(allowed: Iterable[str], value: Check) -> Check:
    """A mapping whose keys are among ``allowed`` and whose values ``value`` checks at
    ``<key>.<name>``; returns a dict in the order given."""
    allowed = tuple(allowed)

    def check(v, k):
        mapping = check_mapping_keys(v, k, allowed)
        return {name: value(x, f"{k}.{name}") for name, x in mapping.items()}
    return check


def parse_typed(registry: Mapping[str, type[Spec]], value: Any, key: str, ctx: Any = None,
                default: str | None = None) -> Spec:
    """Parse a mapping by the spec its ``type`` names in ``registry`` (the closest named when
    unknown); a bare string is the type alone. ``default`` is the type when none is given."""
    if isinstance(value, str):
        if value not in registry:
            raise unknown_type(key, value, registry)
        value = {"type": value}
    if not isinstance(value, Mapping):
        raise RecipeError(f"{key} should be a mapping with a 'type' but is {short(value)}")
    kind = value.get("type", default)
    if kind is None:
        raise RecipeError(f"{key}: missing required key 'type' (one of: {', '.join(registry)})")
    if not isinstance(kind, str) or kind not in registry:
        raise unknown_type(f"{key}.type", kind, registry)
    return registry[kind].parse(value, key, ctx)


def mapping() -> Check:
    """A mapping, kept as given (parsed further by a ``check`` hook that has the context)."""
    def check(v, k):
        if not isinstance(v, Mapping):
            raise RecipeError(f"{k} should be a mapping but is {short(v)}")
        return dict(v)
    return check


def internal(default: Any = None) -> Any:
    """A field that is not a recipe key (set by a ``check`` hook, e.g. the entry's key path)."""
    return dataclasses.field(default=default, metadata={"internal": True})


def unknown_type(key: str, name: Any, allowed: Iterable[str]) -> RecipeError:
    """The error for an unknown ``type``, naming the closest allowed one."""
    allowed = list(allowed)
    close = difflib.get_close_matches(str(name), allowed, n=1, cutoff=0.6)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return RecipeError(f"{key} should be one of {', '.join(allowed)} but is '{short(name)}'{hint}")


# -- checks of artifacts read back (nested blocks kept as written) ---------------------------
def finite_tree(v: Any, k: str, depth: int = 0) -> Any:
    """A nested block of mappings and lists whose numbers are all finite (strings, booleans and
    nulls pass): a NaN or an infinity anywhere is refused with its key path."""
    if depth > 8:
        raise RecipeError(f"{k}: nested too deep")
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    if isinstance(v, (int, float)):
        if not math.isfinite(v):
            raise RecipeError(f"{k} should be a finite number but is {short(v)}")
        return v
    if isinstance(v, dict):
        for name, x in v.items():
            finite_tree(x, f"{k}.{name}", depth + 1)
        return v
    if isinstance(v, list):
        for i, x in enumerate(v):
            finite_tree(x, f"{k}[{i}]", depth + 1)
        return v
    raise RecipeError(f"{k} should be a number, string, list or mapping but is {short(v)}")


def block() -> Any:
    """A mapping whose numbers are finite (a certificate, a set, a block of matrices)."""
    def check(v, k):
        return finite_tree(mapping()(v, k), k)
    return check


def array(shape: tuple | None = None) -> Any:
    """A finite numeric array (nested lists), of ``shape`` when given."""
    def check(v, k):
        finite_tree(v, k)
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise RecipeError(f"{k} should be a rectangular array of numbers but is "
                              f"{short(v)}") from None
        if shape is not None and a.shape != tuple(shape):
            raise RecipeError(f"{k} has shape {a.shape} but should be {tuple(shape)}")
        return v
    return check
