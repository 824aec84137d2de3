"""Validating functions for values that enter from recipes, model files and arguments.

Each takes the value, the ``key`` it came from (a dotted recipe path such as
``synthesize.controllers[2].Q``) and what is expected, and returns a clean numpy value or raises
:class:`~quadsyn.errors.RecipeError` with one line in the style "key has shape X but should be Y".

This module is the one home of the message helpers too: :func:`short` quotes a value (``repr``
style, so names appear as ``'name'``), :func:`closest_hint` names the closest valid name
("did you mean 'x'?"), :func:`unknown_key` and :func:`not_one_of` build the two refusals that
use it, and :func:`check_keys` refuses unknown and missing keys of a mapping.
:mod:`quadsyn.spec` builds its field checks on these.
"""

from __future__ import annotations

import difflib
import re
import sys
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from .errors import RecipeError

NAME_CHARS = "letters, digits, '_', '-' and '.' (not leading)"


def too_big(value: Any) -> bool:
    """An integer beyond the range of a float (YAML reads 400 digits as an exact int, which
    ``float`` then refuses with OverflowError)."""
    return (isinstance(value, (int, np.integer)) and not isinstance(value, bool)
            and abs(int(value)) > sys.float_info.max)


def too_big_error(key: str, value: int, error: type[Exception] = RecipeError) -> Exception:
    """The error for an integer :func:`too_big` for a float, with its size (not its digits)."""
    v = abs(int(value))
    digits = len(str(v)) if v.bit_length() < 14000 else int(v.bit_length() * 0.30103) + 1
    return error(f"{key} should be a finite number but is an integer of about {digits} digits "
                 "(beyond the range of a float)")


def _is_number(v: Any) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float, np.integer, np.floating))


def _shape_of(value: Any, key: str, error: type[Exception]) -> tuple[int, ...]:
    """The shape of a number or a rectangular nested list of numbers; refuse anything else.

    Runs before ``np.asarray`` so that no user value reaches numpy unguarded: ragged lists,
    strings, mappings and deep nesting are refused with the key path.
    """
    if _is_number(value):
        if too_big(value):
            raise too_big_error(key, value, error)
        return ()
    if isinstance(value, np.ndarray) and value.dtype.kind in "iuf":
        return value.shape
    if not isinstance(value, (list, tuple)):
        raise error(f"{key} should be a number or a list of numbers but is {short(value)}")
    if not value:
        return (0,)
    shapes = []
    for i, v in enumerate(value):
        if isinstance(v, (list, tuple)) and len(key) > 200:
            raise error(f"{key[:60]}...: nested too deep")
        shapes.append(_shape_of(v, f"{key}[{i}]", error))
    if any(s != shapes[0] for s in shapes):
        lens = [s[0] if s else "a number" for s in shapes]
        raise error(f"{key} should be a list of equal-length rows but its rows have lengths "
                    f"{short(lens)}")
    if len(shapes[0]) >= 2:
        raise error(f"{key} has more than two levels of lists")
    return (len(value), *shapes[0])


def short(value: Any, limit: int = 60) -> str:
    """``repr`` of ``value`` cut to one short line (messages never quote long values).

    Strings come out quoted (``'name'``): the one quoting style of names in messages.
    """
    text = repr(value).replace("\n", " ")
    return text if len(text) <= limit else text[:limit - 3] + "..."


def closest_hint(name: Any, allowed: Iterable[Any]) -> str:
    """``"did you mean 'x'?"`` for the valid name closest to ``name``, or ``""`` if none is close.
    """
    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, [str(a) for a in allowed], n=1, cutoff=0.6)
    return f"did you mean {short(close[0])}?" if close else ""


def hint_or_choices(name: Any, allowed: Iterable[Any]) -> str:
    """:func:`closest_hint` for ``name``, or ``"expected one of ..."`` (all of ``allowed``)
    when none is close: a long list only when there is no better word to give."""
    allowed = list(allowed)
    return closest_hint(name, allowed) or f"expected one of {', '.join(map(str, allowed))}"


def unknown_key(key: str, name: Any, allowed: Iterable[str],
                error: type[Exception] = RecipeError) -> Exception:
    """The error for an unknown key of the mapping at ``key``, naming the closest allowed one."""
    allowed = list(allowed)
    hint = closest_hint(str(name), allowed)
    return error(f"{key}: unknown key {short(str(name))} ({hint + ' ' if hint else ''}expected "
                 f"one of: {', '.join(allowed)})")


def not_one_of(key: str, value: Any, choices: Iterable[Any],
               error: type[Exception] = RecipeError) -> Exception:
    """The error for a value (a choice, a ``type``) that is none of ``choices``."""
    choices = list(choices)
    hint = closest_hint(value, choices)
    return error(f"{key} should be one of {', '.join(map(str, choices))} but is "
                 f"{short(value)}{f' ({hint})' if hint else ''}")


def check_name(value: Any, key: str, error: type[Exception] = RecipeError) -> str:
    """A user-chosen name that will appear in file names and solver names."""
    if not isinstance(value, str) or not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.\-]{0,63}", value):
        raise error(f"{key} should be a name of 1-64 {NAME_CHARS} but is {short(value)}")
    return value


def check_keys(mapping: Any, key: str, allowed: Iterable[str], required: Iterable[str] = (),
               error: type[Exception] = RecipeError) -> dict:
    """Return ``mapping`` as a dict after checking it has no unknown and no missing keys."""
    if not isinstance(mapping, Mapping):
        raise error(f"{key} should be a mapping but is {type(mapping).__name__}")
    allowed = list(allowed)
    for k in mapping:
        if k not in allowed:
            raise unknown_key(key, k, allowed, error)
    missing = [k for k in required if k not in mapping]
    if missing:
        raise error(f"{key}: missing required key '{missing[0]}'")
    return dict(mapping)


def check_float(value: Any, key: str, *, positive: bool = False, nonnegative: bool = False,
                minimum: float | None = None, maximum: float | None = None, why: str = "",
                error: type[Exception] = RecipeError) -> float:
    """Return ``value`` as a finite float, optionally > 0 or >= 0, and within
    [``minimum``, ``maximum``] (``why`` says where the limit comes from)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise error(f"{key} should be a number but is {short(value)}")
    if too_big(value):
        raise too_big_error(key, value, error)
    value = float(value)
    if not np.isfinite(value):
        raise error(f"{key} should be finite but is {value}")
    if positive and value <= 0:
        raise error(f"{key} should be positive but is {value:g}")
    if nonnegative and value < 0:
        raise error(f"{key} should be non-negative but is {value:g}")
    reason = f" ({why})" if why else ""
    if minimum is not None and value < minimum:
        raise error(f"{key} should be at least {minimum:g}{reason} but is {value:g}")
    if maximum is not None and value > maximum:
        raise error(f"{key} should be at most {maximum:g}{reason} but is {value:g}")
    return value


def check_int(value: Any, key: str, *, minimum: int | None = None,
              maximum: int | None = None, why: str = "",
              error: type[Exception] = RecipeError) -> int:
    """Return ``value`` as an int, optionally >= ``minimum`` and <= ``maximum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise error(f"{key} should be an integer but is {short(value)}")
    if minimum is not None and value < minimum:
        raise error(f"{key} should be at least {minimum} but is {value}")
    if maximum is not None and value > maximum:
        raise error(f"{key} should be at most {maximum}{f' ({why})' if why else ''} but is "
                    f"{value}")
    return int(value)


def check_vector(value: Any, key: str, n: int | None = None, *, positive: bool = False,
                 nonnegative: bool = False, error: type[Exception] = RecipeError) -> np.ndarray:
    """Return ``value`` as a finite float vector of length ``n``.

    A plain number stands for a vector of that value: ``n`` copies, or (``n`` is None, any
    length is taken) a vector of one.
    """
    if _is_number(value):
        value = [value] * (1 if n is None else n)
    _shape_of(value, key, error)
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 1 or (n is not None and arr.shape[0] != n):
        want = f"({n},)" if n is not None else "(n,)"
        raise error(f"{key} has shape {arr.shape} but should be {want}")
    if not np.all(np.isfinite(arr)):
        raise error(f"{key} should be finite but is {short(arr.tolist())}")
    if positive and np.any(arr <= 0):
        raise error(f"{key} should be positive but is {short(arr.tolist())}")
    if nonnegative and np.any(arr < 0):
        raise error(f"{key} should be non-negative but is {short(arr.tolist())}")
    return arr


def check_matrix(value: Any, key: str, shape: tuple[int, int], *,
                 error: type[Exception] = RecipeError) -> np.ndarray:
    """Return ``value`` as a finite float matrix of the given shape."""
    got = _shape_of(value, key, error)
    if got != tuple(shape):
        raise error(f"{key} has shape {got} but should be {tuple(shape)}")
    arr = np.asarray(value, dtype=float)
    if arr.shape != tuple(shape):
        raise error(f"{key} has shape {arr.shape} but should be {tuple(shape)}")
    if not np.all(np.isfinite(arr)):
        raise error(f"{key} should be finite")
    return arr


def check_weight(value: Any, key: str, n: int, *, positive: bool = False,
                 error: type[Exception] = RecipeError) -> np.ndarray:
    """Return a weight given as a diagonal (list of n) or an n x n symmetric PSD matrix."""
    if len(_shape_of(value, key, error)) == 2:
        mat = check_matrix(value, key, (n, n), error=error)
        if not np.allclose(mat, mat.T):
            raise error(f"{key} should be symmetric")
        eig = np.linalg.eigvalsh(mat)
        if eig.min() < (1e-12 if positive else -1e-12):
            raise error(f"{key} should be positive {'definite' if positive else 'semidefinite'} "
                        f"but its smallest eigenvalue is {eig.min():g}")
        return mat
    diag = check_vector(value, key, n, positive=positive, nonnegative=not positive, error=error)
    return np.diag(diag)


def check_choice(value: Any, key: str, choices: Iterable[str],
                 error: type[Exception] = RecipeError) -> str:
    """Return ``value`` if it is one of ``choices``."""
    choices = list(choices)
    if isinstance(value, (list, dict)) or value not in choices:
        raise not_one_of(key, value, choices, error)
    return value


def check_name_map(value: Any, key: str, error: type[Exception] = RecipeError) -> dict:
    """A mapping of canonical names to the names of a file's columns or variables (str -> str)."""
    if not isinstance(value, Mapping) or not all(isinstance(k, str) and isinstance(v, str)
                                                 for k, v in value.items()):
        raise error(f"{key} should map canonical names to names in the file but is "
                    f"{short(value)}")
    return dict(value)


def check_utf8_name(path, key: str, error: type[Exception] = RecipeError) -> None:
    """Refuse a path whose name is not valid UTF-8 (a file named on another system): every
    path quadsyn reads is written into its UTF-8 artifacts and pages."""
    import os
    text = os.fsdecode(path) if isinstance(path, bytes) else str(path)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        shown = os.fsencode(text).decode("utf-8", "backslashreplace")
        raise error(f"{key}: the file name {shown} is not valid UTF-8; quadsyn writes every "
                    "path into UTF-8 artifacts: rename the file (e.g. with convmv) and run "
                    "again") from None


def check_file(path, key: str, expected: str, *, folder_ok: bool = False,
               error: type[Exception] = RecipeError):
    """``path`` if it names an existing regular file (or folder, with ``folder_ok``).

    Paths the file system cannot take (too long, a NUL byte) are refused like missing ones.
    """
    from pathlib import Path
    text = str(path)
    shown = text if len(text) <= 200 else text[:100] + "..." + text[-40:]
    if "\x00" in text:
        raise error(f"{key}: the path holds a NUL character (expected {expected})")
    check_utf8_name(path, key, error)
    try:
        p = Path(path)
        if not p.exists():
            raise error(f"{key}: file {shown} does not exist (expected {expected})")
        if not (p.is_file() or (folder_ok and p.is_dir())):
            what = "a folder" if p.is_dir() else "not a regular file"
            raise error(f"{key}: {shown} is {what} (expected {expected})")
    except OSError as exc:
        raise error(f"{key}: cannot use the path {shown} ({exc.strerror})") from None
    return p
