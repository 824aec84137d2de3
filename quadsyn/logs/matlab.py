"""MATLAB (.mat, v5 or v7.3) flight logs: the M100 layout, or any layout named by ``variables:``.

``variables`` maps canonical signals (``t`` or ``dt``; ``x, y, z, psi``; body ``u_l, u_m, u_n,
omega`` or world ``vx, vy, vz, psi_rate``; ``u_l_ref ... omega_ref``; optionally the desired
trajectory ``x_d, y_d, z_d, psi_d``, its rate ``x_d_dot ... psi_d_dot`` (world frame) and a
kinematic law's command ``u_l_c, u_m_c, u_n_c, omega_c`` (body frame)) to variable names, with
a row index where the variable is a matrix (``"h[0]"``). A matrix is indexed along its shorter
dimension (MATLAB logs keep one signal per row). ``dt`` is a variable of sample periods: time is
their running sum, dt[k] being the period from sample k to k+1. Signals of unequal length are
cut to the shortest, with a warning that names them.

A v7.3 file (HDF5) is read with h5py (:mod:`quadsyn.logs.matlab_h5`) into the layout scipy
gives a v5 file; everything after :func:`load_mat` is the same for both.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np

from ..errors import LogError
from .flightlog import (
    DESIRED,
    DESIRED_RATE,
    ETA,
    MU,
    MU_CMD,
    MU_REF,
    MU_WORLD,
    DataWarning,
    FlightLog,
    make_flight_log,
    optional_groups,
)

SIGNALS = ("t", "dt", *ETA, *MU, *MU_WORLD, *MU_REF, *DESIRED, *DESIRED_RATE, *MU_CMD)
_REF = re.compile(r"^\s*([A-Za-z_]\w*)\s*(?:\[\s*(\d+)\s*\])?\s*$")


def _loadmat_child(path: str, conn) -> None:
    import faulthandler

    import scipy.io as sio

    from .matlab_h5 import is_v73, load_mat73
    faulthandler.disable()                # a crash here is expected on corrupt files: no dump
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")   # duplicated 'None' variables in the M100 files
            conn.send(("ok", load_mat73(path) if is_v73(path) else sio.loadmat(path)))
    except Exception as exc:  # scipy raises several unrelated types for corrupt files
        conn.send(("error", f"{type(exc).__name__}: {exc}"[:200]))
    finally:
        conn.close()


def load_mat(path: Path) -> dict:
    """The variables of a .mat file, read in a child process.

    A v5 file is read by scipy, a v7.3 (HDF5) file by h5py. scipy's MATLAB reader can die of
    a bus error or segmentation fault on a corrupt file (found
    by the hostile-input tests); in a forked child that becomes a LogError instead of the loss
    of the whole command.
    """
    import multiprocessing as mp
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_loadmat_child, args=(str(path), send), daemon=True)
    child.start()
    send.close()
    try:
        status, payload = recv.recv()
    except EOFError:
        status, payload = "crash", None
    child.join()
    if status == "ok":
        return payload
    why = payload if status == "error" else f"the reader stopped with exit code {child.exitcode}"
    raise LogError(f"{path}: not a readable MATLAB file ({why})")


def numeric(path: Path, name: str, value) -> np.ndarray:
    """A MATLAB variable as a real float array, or a LogError naming what it holds instead.

    Strings, cells, structs, sparse matrices, empty arrays and complex values are refused, never
    coerced (``np.asarray(complex, float)`` would drop the imaginary part without a word).
    """
    if hasattr(value, "tocsr"):
        raise LogError(f"{path}: variable '{name}' is a sparse matrix; save it as a full one")
    if not isinstance(value, np.ndarray):
        raise LogError(f"{path}: variable '{name}' holds a {type(value).__name__}, not numbers")
    kind = value.dtype.kind
    what = {"U": "text", "S": "text", "O": "a cell array", "V": "a struct"}.get(kind)
    if what is not None:
        raise LogError(f"{path}: variable '{name}' holds {what}, not numbers")
    if kind == "c":
        imag = float(np.max(np.abs(value.imag))) if value.size else 0.0
        raise LogError(f"{path}: variable '{name}' holds complex values (largest imaginary part "
                       f"{imag:.3g}); quadsyn reads real signals")
    if value.size == 0:
        raise LogError(f"{path}: variable '{name}' is empty")
    return np.asarray(value, dtype=float)


def read_mat(path: Path, time: str, variables: dict | None = None,
             key: str = "identify.variables") -> FlightLog:
    """A .mat log: the M100 layout without ``variables``, the named layout with them."""
    d = load_mat(path)
    if variables:
        return _read_mapped(path, d, variables, time, key)
    return _read_m100(path, d, time)


def _signal(path: Path, d: dict, canon: str, ref: str, key: str) -> np.ndarray:
    m = _REF.match(ref)
    if m is None:
        raise LogError(f"{path}: {key}.{canon} = {ref!r} should be a variable name, optionally "
                       "with a row index such as h[0]")
    name, row = m.group(1), m.group(2)
    if name not in d:
        have = ", ".join(k for k in d if not k.startswith("__"))
        raise LogError(f"{path}: {key}.{canon} names variable '{name}', which the file does not "
                       f"have (it has {have})")
    arr = numeric(path, name, d[name])
    arr = np.atleast_2d(arr) if arr.ndim < 2 else arr
    if arr.ndim != 2:
        raise LogError(f"{path}: {key}.{canon}: variable '{name}' has shape {arr.shape} but "
                       "should be a vector or a matrix")
    if arr.shape[1] < arr.shape[0]:
        arr = arr.T                                  # one signal per row
    if row is None:
        if arr.shape[0] != 1:
            raise LogError(f"{path}: {key}.{canon}: variable '{name}' has shape "
                           f"{np.shape(d[name])}; give a row, e.g. {name}[0]")
        return arr[0]
    r = int(row)
    if r >= arr.shape[0]:
        raise LogError(f"{path}: {key}.{canon} = {ref!r}: variable '{name}' has only "
                       f"{arr.shape[0]} rows (indices 0..{arr.shape[0] - 1})")
    return arr[r]


def _read_mapped(path: Path, d: dict, variables: dict, time: str, key: str) -> FlightLog:
    unknown = [c for c in variables if c not in SIGNALS]
    if unknown:
        from ..checks import hint_or_choices, short
        raise LogError(f"{path}: {key} maps unknown canonical name {short(unknown[0])} "
                       f"({hint_or_choices(unknown[0], SIGNALS)})")
    sig = {c: _signal(path, d, c, ref, key) for c, ref in variables.items()}
    for group, what in ((ETA, "position/yaw"), (MU_REF, "commands")):
        missing = [c for c in group if c not in sig]
        if missing:
            raise LogError(f"{path}: {key} has no '{missing[0]}' ({what}: needs "
                           f"{', '.join(group)})")
    body = all(c in sig for c in MU)
    if not body and not all(c in sig for c in MU_WORLD):
        raise LogError(f"{path}: {key} has no measured velocity: map body-frame "
                       f"{', '.join(MU)} or world-frame {', '.join(MU_WORLD)}")
    if time == "nominal" or "dt" not in sig:
        if "t" not in sig:
            raise LogError(f"{path}: {key} has no time: map 't' (time stamps) or 'dt' "
                           "(sample periods)")
        tkey = "t"
    else:
        tkey = "dt"
    vel = MU if body else MU_WORLD
    desired = DESIRED if all(c in sig for c in DESIRED) else ()
    extra = optional_groups(path, sig, key)
    used = (tkey, *ETA, *vel, *MU_REF, *desired, *(c for g in extra.values() for c in g))
    lengths = {c: sig[c].shape[0] for c in used}
    n = min(lengths.values())
    notes = []
    longer = [f"{variables[c]} ({lengths[c]})" for c in used if lengths[c] > n]
    if longer:
        msg = (f"signals of unequal length cut to the shortest, {n} samples: "
               f"{', '.join(dict.fromkeys(longer))}")
        warnings.warn(f"{path}: {msg}", DataWarning, stacklevel=3)
        notes.append(msg)
    if tkey == "dt":
        t = np.concatenate([[0.0], np.cumsum(sig["dt"][:n - 1])])   # dt[k]: period k -> k+1
    else:
        t = sig["t"][:n]
    col = lambda names: np.column_stack([sig[c][:n] for c in names])  # noqa: E731
    kw = {"mu": col(MU)} if body else {"v_world": col(MU_WORLD)}
    kw.update({field: col(names) for field, names in extra.items()})
    return make_flight_log(str(path), t, col(ETA), col(MU_REF), notes=tuple(notes),
                           desired=col(DESIRED) if desired else None, **kw)


def _read_m100(path: Path, d: dict, time: str) -> FlightLog:
    """MATLAB files laid out like the M100 flights: t, dt, h, hp, ul_ref, um_ref, un_ref, w_ref."""
    needed = ("h", "hp", "ul_ref", "um_ref", "un_ref", "w_ref")
    missing = [k for k in needed if k not in d]
    if missing:
        raise LogError(f"{path}: missing variable '{missing[0]}' (an M100-style .mat needs "
                       f"{', '.join(needed)} and t or dt; map other layouts with variables:)")
    h, hp = numeric(path, "h", d["h"]), numeric(path, "hp", d["hp"])
    refs = [numeric(path, k, d[k]).ravel() for k in needed[2:]]
    n = refs[0].shape[0]
    if any(r.shape[0] != n for r in refs):
        raise LogError(f"{path}: ul_ref, um_ref, un_ref, w_ref have different lengths "
                       f"{[r.shape[0] for r in refs]}")
    for name, arr in (("h", h), ("hp", hp)):
        if arr.ndim != 2 or arr.shape[0] != 4 or arr.shape[1] < n:
            raise LogError(f"{path}: {name} has shape {arr.shape} but should be (4, {n})")
    if time == "measured" and "dt" in d:
        dt = numeric(path, "dt", d["dt"]).ravel()[:n]
        if dt.shape[0] < n:
            raise LogError(f"{path}: dt has {dt.shape[0]} samples but the commands have {n}")
        t = np.concatenate([[0.0], np.cumsum(dt[:-1])])   # dt[k] is the period from k to k+1
    elif "t" in d:
        t = numeric(path, "t", d["t"]).ravel()[:n]
    else:
        raise LogError(f"{path}: missing variable 't' or 'dt' (time)")
    return make_flight_log(str(path), t, h[:, :n].T, np.column_stack(refs), v_world=hp[:, :n].T)
