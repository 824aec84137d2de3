"""The batched plant step compiled: ``batch_plant.c`` built once per machine and loaded.

:func:`native_rk4` returns the compiled RK4 piece of :class:`quadsyn.sim.batch_plant.
BatchVelocityLoop` (the C source beside this module, the same operations in the same order,
compiled with ``-O2 -ffp-contract=off``: no fused multiply-adds, no fast-math), cached as
``<cache>/batch/velocity_loop_<sha>.so`` (``$QUADSYN_CACHE`` or ``~/.cache/quadsyn``, the
solvers' cache; a file lock and an atomic rename make concurrent workers compile it once).
Without a C compiler, or where the cache cannot be written, it returns None and the numpy
step is used: the numbers are the same to rounding, only slower (``benchmarks/sweep_cost.py``
measures both).
"""

from __future__ import annotations

import ctypes
import fcntl
import hashlib
import os
import shutil
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).with_name("batch_plant.c")
FLAGS = ("-O2", "-ffp-contract=off", "-fno-fast-math", "-fPIC", "-shared")


class Constants(ctypes.Structure):
    """The shared constants of the C step (``Constants`` in batch_plant.c)."""

    _fields_ = [("kv", ctypes.c_double * 3), ("ki", ctypes.c_double * 3), ("g", ctypes.c_double),
                ("xi_max", ctypes.c_double), ("tilt_max", ctypes.c_double),
                ("k_r", ctypes.c_double), ("c_att", ctypes.c_double),
                ("c_rate", ctypes.c_double), ("u_min", ctypes.c_double),
                ("u_max", ctypes.c_double), ("T_inv", ctypes.c_double * 16),
                ("T", ctypes.c_double * 16)]


def _build(path: Path) -> None:
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        raise OSError("no C compiler")
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.is_file():
            return
        with tempfile.TemporaryDirectory(prefix=".build-batch-", dir=path.parent) as tmp:
            part = Path(tmp) / path.name
            proc = subprocess.run([cc, *FLAGS, str(SOURCE), "-o", str(part), "-lm"],
                                  capture_output=True, text=True)
            if proc.returncode != 0:
                raise OSError(proc.stderr.strip()[:200])
            os.replace(part, path)


@lru_cache(maxsize=1)
def native_rk4():
    """The compiled ``quadsyn_vl_rk4`` (ctypes function), or None where it cannot be built;
    ``QUADSYN_BATCH_NATIVE=0`` keeps the numpy step."""
    if os.environ.get("QUADSYN_BATCH_NATIVE", "1") == "0":
        return None
    from ..controllers.solver_cache import cache_dir
    sha = hashlib.sha256(SOURCE.read_bytes() + " ".join(FLAGS).encode()).hexdigest()[:24]
    path = cache_dir() / "batch" / f"velocity_loop_{sha}.so"
    try:
        if not path.is_file():
            _build(path)
        lib = ctypes.CDLL(str(path))
    except OSError:
        return None
    fn = lib.quadsyn_vl_rk4
    fn.restype = None
    fn.argtypes = [ctypes.c_int, ctypes.c_int] + [ctypes.c_void_p] * 8 + \
        [ctypes.POINTER(Constants)]
    return fn


def constants(plant) -> Constants:
    """The :class:`Constants` of a :class:`~quadsyn.sim.batch_plant.BatchVelocityLoop`."""
    k = Constants()
    k.kv[:], k.ki[:] = list(plant.kv), list(plant.ki)
    k.g, k.xi_max, k.tilt_max, k.k_r = plant.g, plant.xi_max, plant.tilt_max, plant.k_r
    k.c_att, k.c_rate, k.u_min, k.u_max = plant.c_att, plant.c_rate, plant.u_min, plant.u_max
    k.T_inv[:] = list(np.ascontiguousarray(plant.T_inv, float).ravel())
    k.T[:] = list(np.ascontiguousarray(plant.T, float).ravel())
    return k
