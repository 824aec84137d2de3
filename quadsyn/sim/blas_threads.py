"""numpy's OpenBLAS held to one thread while a batch flies.

The batched loop multiplies small matrices by (draws x a few) arrays thousands of times;
OpenBLAS splits those over threads, and on a loaded machine (or two sweep workers on two
cores) the threads wait on each other: a (1000 x 6) @ (6 x 120) product measured 7.9 ms
threaded against 0.38 ms on one thread. Each sweep worker is already one process per core, so
:func:`one_blas_thread` sets numpy's OpenBLAS to one thread for the duration and restores it.
Where the library or its entry points are not found (another BLAS), it does nothing. The
split only changes which thread computes which block of the product, not the arithmetic.
"""

from __future__ import annotations

import ctypes
from contextlib import contextmanager
from functools import lru_cache

_PREFIXES = ("scipy_openblas", "openblas")
_SUFFIXES = ("64_", "")


@lru_cache(maxsize=1)
def _entry_points():
    """(set, get) of the OpenBLAS numpy loaded, or None."""
    try:
        import numpy  # noqa: F401  (loads its BLAS)
        with open("/proc/self/maps") as fh:
            paths = sorted({ln.split()[-1] for ln in fh if "openblas" in ln.lower()
                            and ln.split()[-1].startswith("/")})
    except OSError:
        return None
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for pre in _PREFIXES:
            for suf in _SUFFIXES:
                s, g = f"{pre}_set_num_threads{suf}", f"{pre}_get_num_threads{suf}"
                if hasattr(lib, s) and hasattr(lib, g):
                    setter, getter = getattr(lib, s), getattr(lib, g)
                    setter.argtypes, getter.restype = [ctypes.c_int], ctypes.c_int
                    return setter, getter
    return None


@contextmanager
def one_blas_thread():
    """numpy's OpenBLAS on one thread inside the block (no-op where it is not found)."""
    ep = _entry_points()
    if ep is None:
        yield
        return
    setter, getter = ep
    before = getter()
    setter(1)
    try:
        yield
    finally:
        setter(before)
