"""Typed recipe specs: frozen dataclasses parsed from YAML mappings when the recipe is loaded.

Every recipe element that has options (a controller family, a plant, a reference, an initial
state, a stage's section, ...) declares a spec class::

    @dataclass(frozen=True)
    class KinematicSpec(Spec):
        name: str = required(identifier(), doc="the controller's name")
        K1: np.ndarray = required(vector(4, positive=True), doc="gain on the pose error")
        period_s: float = option(number(positive=True), 1 / 30, doc="control period", unit="s")

``KinematicSpec.parse(mapping, key, ctx)`` checks that ``mapping`` is a mapping, refuses unknown
keys (naming the closest valid one), reports missing required keys, runs each field's check on
its value with the key path ``<key>.<field>``, and finally calls the spec's ``check(key, ctx)``
hook for rules that join several fields or other recipe elements (cross-references). Errors are
:class:`~quadsyn.errors.RecipeError` with one line naming the key path.

The field checks below (:func:`number`, :func:`vector`, :func:`choice`, ...) wrap the value
checks of :mod:`quadsyn.checks` and are :class:`FieldCheck` objects: besides checking, each
says what it accepts (``kind``, e.g. "vector of 4", and ``accepts``, e.g. "each > 0"), which
:meth:`Spec.options` lists with each field's default, unit and ``doc`` for the recipe reference
(:mod:`quadsyn.recipe_docs`).
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
from collections.abc import Callable, Iterable, Mapping
from pathlib import PurePath
from typing import Any, ClassVar, NamedTuple

import numpy as np

from .checks import (
    NAME_CHARS,
    check_choice,
    check_float,
    check_int,
    check_keys,
    check_matrix,
    check_name,
    check_name_map,
    check_vector,
    check_weight,
    not_one_of,
    short,
    too_big,
    too_big_error,
)
from .errors import RecipeError

Check = Callable[[Any, str], Any]
_REQUIRED = dataclasses.MISSING


class FieldCheck:
    """A field's check ``check(value, key) -> clean value`` that says what it accepts.

    Parameters
    ----------
    fn : callable
        ``fn(value, key)``: the clean value, or a RecipeError naming ``key``.
    kind : str
        The kind of value, e.g. ``"float"``, ``"vector of 4"``, ``"mapping"``.
    accepts : str, optional
        The range, e.g. ``"> 0"``, ``"one of fast, ipopt"``.
    spec : type, optional
        The spec class a nested mapping is parsed into (listed in its own table).
    """

    __slots__ = ("fn", "kind", "accepts", "spec")

    def __init__(self, fn: Check, kind: str, accepts: str = "", spec: type | None = None):
        self.fn, self.kind, self.accepts, self.spec = fn, kind, accepts, spec

    def __call__(self, value: Any, key: str) -> Any:
        return self.fn(value, key)

    def __repr__(self) -> str:
        return f"FieldCheck({self.kind!r}, {self.accepts!r})"


def described(kind: str, accepts: str = "", spec: type | None = None
              ) -> Callable[[Check], FieldCheck]:
    """Decorate a hand-written check function with what it accepts (see :class:`FieldCheck`)."""
    return lambda fn: FieldCheck(fn, kind, accepts, spec)


def _field(check: Check, doc: str, unit: str, **kw) -> Any:
    return dataclasses.field(metadata={"check": check, "doc": doc, "unit": unit}, **kw)


def required(check: Check, doc: str = "", unit: str = "") -> Any:
    """A field that the recipe must give; ``check(value, key)`` returns the clean value.

    ``doc`` is its meaning in one line, ``unit`` its unit (e.g. ``"s"``, ``"rad/s"``).
    """
    return _field(check, doc, unit)


def option(check: Check, default: Any, doc: str = "", unit: str = "") -> Any:
    """A field with a default (used as given, not passed through ``check``)."""
    if isinstance(default, (list, dict, set)):
        return _field(check, doc, unit, default_factory=lambda: type(default)(default))
    if isinstance(default, np.ndarray):
        return _field(check, doc, unit, default_factory=default.copy)
    return _field(check, doc, unit, default=default)


class Option(NamedTuple):
    """One recipe key of a spec, as listed by :meth:`Spec.options`."""

    key: str
    kind: str
    accepts: str
    required: bool
    default: Any
    unit: str
    doc: str
    spec: type | None          # the spec class of a nested mapping, if any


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
    def options(cls) -> tuple[Option, ...]:
        """Every recipe key of the spec (not ``extra_keys``) with what it accepts, its default,
        unit and meaning, in the order of :meth:`keys`."""
        out = []
        for f in dataclasses.fields(cls):
            if f.metadata.get("internal"):
                continue
            check = f.metadata["check"]
            need = f.default is _REQUIRED and f.default_factory is _REQUIRED
            default = None if need else (f.default if f.default is not _REQUIRED
                                         else f.default_factory())
            out.append(Option(f.name, getattr(check, "kind", ""), getattr(check, "accepts", ""),
                              need, default, f.metadata.get("unit", ""),
                              f.metadata.get("doc", ""), getattr(check, "spec", None)))
        return tuple(out)

    @classmethod
    def parse(cls, value: Any, key: str, ctx: Any = None):
        fields = [f for f in dataclasses.fields(cls) if not f.metadata.get("internal")]
        need = [f.name for f in fields
                if f.default is _REQUIRED and f.default_factory is _REQUIRED]
        mapping = check_keys(value, key.removesuffix(":"), cls.keys(), need)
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

    def files(self) -> tuple:
        """Every file this spec reads, as resolved when the recipe was loaded: each ``Path``
        value of its fields, of nested specs and of their lists and mappings
        (:func:`named_files`). A spec that reads a file it does not hold as a ``Path`` field
        overrides this; ``quadsyn run`` hashes what it returns to decide what is up to date."""
        return named_files([getattr(self, f.name) for f in dataclasses.fields(self)])


@dataclasses.dataclass(frozen=True)
class TypedSpec(Spec):
    """Base of a spec picked by its mapping's ``type`` (a controller family, a plant, a
    reference): ``type`` is accepted, not stored; the registry that picked the class checked it
    (:func:`parse_typed`). Every class of a ``type`` registry derives from it."""

    extra_keys: ClassVar[tuple[str, ...]] = ("type",)


def canonical(value: Any) -> Any:
    """``value`` (a spec, or what a spec field holds) as plain JSON data, the same for equal
    specifications: a spec becomes the mapping of :meth:`Spec.given`, tuples and arrays lists,
    numpy scalars Python numbers, a path its file name (its content is digested elsewhere)."""
    if isinstance(value, Spec):
        return {k: canonical(v) for k, v in value.given().items()}
    if isinstance(value, Mapping):
        return {str(k): canonical(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [canonical(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, PurePath):
        return value.name
    return value


def _refuse(value):
    raise TypeError(f"{type(value).__name__} has no canonical form to digest")  # no repr: ids vary


def digest(value: Any) -> str:
    """sha256 of :func:`canonical` ``value`` serialized with sorted keys."""
    text = json.dumps(canonical(value), sort_keys=True, separators=(",", ":"), default=_refuse)
    return hashlib.sha256(text.encode()).hexdigest()


def subkey(key: str, name: str) -> str:
    """The key path of ``name`` inside ``key``: ``key.name``, or ``file: name`` for a key that
    names a file (ending in ':')."""
    return f"{key} {name}" if key.endswith(":") else f"{key}.{name}"


# -- field checks, named for what they accept (each wraps a validator of quadsyn.checks) -------
def _bounds(positive: bool = False, nonnegative: bool = False, minimum: float | None = None,
            maximum: float | None = None) -> str:
    """``"> 0"``, ``">= 0, <= 10"``, ...: the range a number check allows."""
    low = minimum is None or minimum <= 0              # a minimum above 0 says more than "> 0"
    parts = ["> 0"] if positive and low else [">= 0"] if nonnegative and minimum is None else []
    if minimum is not None:
        parts.append(f">= {minimum:g}")
    if maximum is not None:
        parts.append(f"<= {maximum:g}")
    return ", ".join(parts)


def number(**kw) -> FieldCheck:
    """A finite float; ``positive=True`` / ``nonnegative=True`` as in ``check_float``."""
    kw_range = {k: kw[k] for k in ("positive", "nonnegative", "minimum", "maximum") if k in kw}
    return FieldCheck(lambda v, k: check_float(v, k, **kw), "float", _bounds(**kw_range))


def integer(**kw) -> FieldCheck:
    kw_range = {k: kw[k] for k in ("minimum", "maximum") if k in kw}
    return FieldCheck(lambda v, k: check_int(v, k, **kw), "integer", _bounds(**kw_range))


def vector(n: int | None = None, **kw) -> FieldCheck:
    """A finite float vector of length ``n`` (a plain number is broadcast)."""
    each = _bounds(**kw)
    return FieldCheck(lambda v, k: check_vector(v, k, n, **kw),
                      "vector" if n is None else f"vector of {n}", f"each {each}" if each else "")


def matrix(shape: tuple[int, int]) -> FieldCheck:
    return FieldCheck(lambda v, k: check_matrix(v, k, shape), f"{shape[0]}x{shape[1]} matrix")


def weight(n: int, **kw) -> FieldCheck:
    """A weight: a diagonal (list of n) or a symmetric n x n matrix."""
    definite = "positive definite" if kw.get("positive") else "positive semidefinite"
    return FieldCheck(lambda v, k: check_weight(v, k, n, **kw),
                      f"diagonal of {n} or {n}x{n} matrix", f"symmetric, {definite}")


def choice(*choices: str) -> FieldCheck:
    return FieldCheck(lambda v, k: check_choice(v, k, choices), "string",
                      f"one of {', '.join(choices)}")


def flag() -> FieldCheck:
    def check(v, k):
        if not isinstance(v, bool):
            raise RecipeError(f"{k} should be true or false but is {short(v)}")
        return v
    return FieldCheck(check, "bool", "true or false")


def identifier() -> FieldCheck:
    """A user-chosen name (it reaches file and solver names): see ``check_name``."""
    return FieldCheck(check_name, "name", f"1-64 {NAME_CHARS}")


def text() -> FieldCheck:
    """A string (a path, a label); not empty."""
    def check(v, k):
        if not isinstance(v, str) or not v:
            raise RecipeError(f"{k} should be a non-empty string but is {short(v)}")
        return v
    return FieldCheck(check, "string", "non-empty")


def either(literal: str, check: Check) -> FieldCheck:
    """``literal`` (e.g. ``'auto'``) or a value accepted by ``check``."""
    def either_check(v, k):
        if isinstance(v, str):
            if v != literal:
                raise RecipeError(f"{k} should be {short(literal)} or a value but is {short(v)}")
            return v
        return check(v, k)
    return FieldCheck(either_check, f"{short(literal)} or {getattr(check, 'kind', 'a value')}",
                      getattr(check, "accepts", ""), getattr(check, "spec", None))


def optional(check: Check, null: Any = None) -> FieldCheck:
    """``None`` (YAML ``null``, then the value is ``null``) or a value accepted by ``check``."""
    return FieldCheck(lambda v, k: copy.copy(null) if v is None else check(v, k),
                      f"{getattr(check, 'kind', 'a value')} or null",
                      getattr(check, "accepts", ""), getattr(check, "spec", None))


def nested(spec: type[Spec]) -> FieldCheck:
    """A mapping parsed into the spec class ``spec`` (its cross-element hook sees no context)."""
    return FieldCheck(lambda v, k: spec.parse(v, k), "mapping", "", spec)


def names(maximum: int | None = None, why: str = "") -> FieldCheck:
    """A non-empty list of distinct user-chosen names, each checked by ``check_name`` (at most
    ``maximum`` of them, ``why`` saying what bounds it)."""
    def check(v, k):
        if not isinstance(v, list) or not v:
            raise RecipeError(f"{k} should be a non-empty list of names but is {short(v)}")
        if maximum is not None and len(v) > maximum:
            raise RecipeError(f"{k} has {len(v):,} names, more than {maximum}"
                              f"{f' ({why})' if why else ''}")
        out: list[str] = []
        for i, x in enumerate(v):
            name = check_name(x, f"{k}[{i}]")
            if name in out:
                raise RecipeError(f"{k}[{i}]: '{name}' is listed twice (also "
                                  f"{k.rpartition('.')[2]}[{out.index(name)}])")
            out.append(name)
        return tuple(out)
    return FieldCheck(check, "list of names", "non-empty, distinct"
                      + (f", at most {maximum}" if maximum is not None else ""))


def name_map() -> FieldCheck:
    """A mapping of canonical names to a file's column or variable names (``check_name_map``)."""
    return FieldCheck(check_name_map, "mapping", "canonical name -> name in the file")


def keyed(allowed: Iterable[str], value: Check) -> FieldCheck:
    """A mapping whose keys are among ``allowed`` and whose values ``value`` checks at
    ``<key>.<name>``; returns a dict in the order given."""
    allowed = tuple(allowed)

    def check(v, k):
        mapping = check_keys(v, k, allowed)
        return {name: value(x, f"{k}.{name}") for name, x in mapping.items()}
    each = " ".join(x for x in (getattr(value, "kind", ""), getattr(value, "accepts", "")) if x)
    return FieldCheck(check, "mapping",
                      f"keys among {', '.join(allowed)}" + (f"; each a {each}" if each else ""))


def parse_typed(registry: Mapping[str, type[Spec]], value: Any, key: str, ctx: Any = None,
                default: str | None = None) -> Spec:
    """Parse a mapping by the spec its ``type`` names in ``registry`` (the closest named when
    unknown); a bare string is the type alone. ``default`` is the type when none is given."""
    if isinstance(value, str):
        if value not in registry:
            raise not_one_of(key, value, registry)
        value = {"type": value}
    if not isinstance(value, Mapping):
        raise RecipeError(f"{key} should be a mapping with a 'type' but is {short(value)}")
    kind = value.get("type", default)
    if kind is None:
        raise RecipeError(f"{key}: missing required key 'type' (one of: {', '.join(registry)})")
    if not isinstance(kind, str) or kind not in registry:
        raise not_one_of(f"{key}.type", kind, registry)
    return registry[kind].parse(value, key, ctx)


def mapping() -> FieldCheck:
    """A mapping, kept as given (parsed further by a ``check`` hook that has the context)."""
    def check(v, k):
        if not isinstance(v, Mapping):
            raise RecipeError(f"{k} should be a mapping but is {short(v)}")
        return dict(v)
    return FieldCheck(check, "mapping")


def internal(default: Any = None) -> Any:
    """A field that is not a recipe key (set by a ``check`` hook, e.g. the entry's key path)."""
    return dataclasses.field(default=default, metadata={"internal": True})


# -- checks of artifacts read back (nested blocks kept as written) ---------------------------
def finite_tree(v: Any, k: str, depth: int = 0) -> Any:
    """A nested block of mappings and lists whose numbers are all finite (strings, booleans and
    nulls pass): a NaN or an infinity anywhere is refused with its key path."""
    if depth > 8:
        raise RecipeError(f"{k}: nested too deep")
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    if isinstance(v, (int, float)):
        if too_big(v):
            raise too_big_error(k, v)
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


def block() -> FieldCheck:
    """A mapping whose numbers are finite (a certificate, a set, a block of matrices)."""
    def check(v, k):
        return finite_tree(mapping()(v, k), k)
    return FieldCheck(check, "mapping", "numbers finite")


def array(shape: tuple | None = None) -> FieldCheck:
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
    return FieldCheck(check, "array" if shape is None else f"array {tuple(shape)}", "finite")


def format_version(current: int, what: str, stage: str, error: type[Exception] = RecipeError
                   ) -> FieldCheck:
    """The ``format`` of an artifact read back: an integer from 1 to ``current`` (a file a newer
    quadsyn wrote is refused, naming the ``stage`` that writes ``what`` again)."""
    def check(v, k):
        n = check_int(v, k, minimum=1)
        if n > current:
            raise error(f"{k} is {n} but this quadsyn reads {what} of format {current} at "
                        f"most; {stage} again with this version")
        return n
    return FieldCheck(check, "integer", f"1 to {current}")


# -- the files a parsed recipe names ---------------------------------------------------------
def named_files(obj: Any, depth: int = 0) -> tuple:
    """The ``Path`` values held anywhere in ``obj`` (dataclasses -- specs and the recipe's
    entries --, lists, tuples and mappings), once each in the order met. A :class:`Spec` is asked
    through :meth:`Spec.files`, so a spec that knows better (a file named by a string) says so.
    Paths are what the loader resolved (against the recipe's folder) and checked to exist."""
    out: list = []

    def add(p):
        if p not in out:
            out.append(p)
    if depth > 12:
        return ()
    if isinstance(obj, PurePath):
        add(obj)
    elif isinstance(obj, Spec) and depth > 0:
        for p in obj.files():
            add(p)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            for p in named_files(getattr(obj, f.name), depth + 1):
                add(p)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            for p in named_files(v, depth + 1):
                add(p)
    elif isinstance(obj, Mapping):
        for v in obj.values():
            for p in named_files(v, depth + 1):
                add(p)
    return tuple(out)
