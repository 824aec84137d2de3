"""Validating functions for values that enter from recipes, model files and arguments.

Each takes the value, the ``key`` it came from (a dotted recipe path such as
``synthesize.controllers[2].Q``) and what is expected, and returns a clean numpy value or raises
:class:`~quadsyn.errors.RecipeError` with one line in the style "key has shape X but should be Y".
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from .errors import RecipeError


def check_keys(mapping: Any, key: str, allowed: Iterable[str], required: Iterable[str] = (),
               error: type[Exception] = RecipeError) -> dict:
    """Return ``mapping`` as a dict after checking it has no unknown and no missing keys."""
    if not isinstance(mapping, Mapping):
        raise error(f"{key} should be a mapping but is {type(mapping).__name__}")
    allowed = list(allowed)
    unknown = [k for k in mapping if k not in allowed]
    if unknown:
        raise error(f"{key}: unknown key '{unknown[0]}' (expected one of: {', '.join(allowed)})")
    missing = [k for k in required if k not in mapping]
    if missing:
        raise error(f"{key}: missing required key '{missing[0]}'")
    return dict(mapping)


def check_float(value: Any, key: str, *, positive: bool = False, nonnegative: bool = False,
                error: type[Exception] = RecipeError) -> float:
    """Return ``value`` as a finite float, optionally > 0 or >= 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise error(f"{key} should be a number but is {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise error(f"{key} should be finite but is {value}")
    if positive and value <= 0:
        raise error(f"{key} should be positive but is {value:g}")
    if nonnegative and value < 0:
        raise error(f"{key} should be non-negative but is {value:g}")
    return value


def check_int(value: Any, key: str, *, minimum: int | None = None,
              error: type[Exception] = RecipeError) -> int:
    """Return ``value`` as an int, optionally >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise error(f"{key} should be an integer but is {value!r}")
    if minimum is not None and value < minimum:
        raise error(f"{key} should be at least {minimum} but is {value}")
    return int(value)


def check_vector(value: Any, key: str, n: int | None = None, *, positive: bool = False,
                 nonnegative: bool = False, error: type[Exception] = RecipeError) -> np.ndarray:
    """Return ``value`` as a finite float vector of length ``n`` (a scalar is broadcast)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and n is not None:
        value = [value] * n
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{key} should be a list of numbers but is {value!r}") from None
    if arr.ndim != 1 or (n is not None and arr.shape[0] != n):
        want = f"({n},)" if n is not None else "(n,)"
        raise error(f"{key} has shape {arr.shape} but should be {want}")
    if not np.all(np.isfinite(arr)):
        raise error(f"{key} should be finite but is {arr.tolist()}")
    if positive and np.any(arr <= 0):
        raise error(f"{key} should be positive but is {arr.tolist()}")
    if nonnegative and np.any(arr < 0):
        raise error(f"{key} should be non-negative but is {arr.tolist()}")
    return arr


def check_matrix(value: Any, key: str, shape: tuple[int, int], *,
                 error: type[Exception] = RecipeError) -> np.ndarray:
    """Return ``value`` as a finite float matrix of the given shape."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{key} should be a matrix (list of rows) but is {value!r}") from None
    if arr.shape != tuple(shape):
        raise error(f"{key} has shape {arr.shape} but should be {tuple(shape)}")
    if not np.all(np.isfinite(arr)):
        raise error(f"{key} should be finite")
    return arr


def check_weight(value: Any, key: str, n: int, *, positive: bool = False,
                 error: type[Exception] = RecipeError) -> np.ndarray:
    """Return a weight given as a diagonal (list of n) or an n x n symmetric PSD matrix."""
    arr = np.asarray(value, dtype=float) if not isinstance(value, (int, float)) else value
    if isinstance(arr, np.ndarray) and arr.ndim == 2:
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
    if value not in choices:
        raise error(f"{key} should be one of {', '.join(map(str, choices))} but is {value!r}")
    return value
