"""Software in the loop: a controller's exported C step flown through ``ctypes`` in place of the
Python step.

:func:`c_library` exports the controller (:func:`quadsyn.export` family hook, into a temporary
folder), adds a small wrapper (``<p>_sil.c``: the state's size and the step on flat arrays, the
harness's own call of the step) and compiles it all as one shared library into
``<cache>/sil/<prefix>_<sha>.so``, ``<sha>`` the sha256 of the export's sources: the same export
compiles once (a file lock serializes concurrent compiles, the library appears by an atomic
rename). The :class:`CLibrary` it returns holds the library's bytes, so a sweep's workers get it
by content (:mod:`quadsyn.sim.sweep`) and install it into their own cache by the same digest.

:class:`CController` flies like the Python controller (name, level, period, ``reset``,
``__call__(t, x, ref) -> u``, ``diagnostics``): it computes the step's inputs exactly as the
exported step documents them (the export's ``step_inputs``; ``u_prev`` the command it returned
last, zeros after a reset) and reads the command and the step's status back.
"""

from __future__ import annotations

import ctypes
import fcntl
import hashlib
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..artifacts import mark_made
from ..controllers.solver_cache import (
    _cache_fault,
    _remove_stale_builds,
    _swept,
    cache_dir,
)
from ..errors import RecipeError

IMPLEMENTATIONS = ("python", "c")
BASELINES = ("kinematic", "dynamic_compensation", "flown_law")
SOURCE_FLAGS = ("-O2", "-std=c99")            # the export's Makefile's CFLAGS (less -Werror)


@dataclass(frozen=True)
class CLibrary:
    """One controller's compiled C step: its export's prefix, family type, ``export.json``
    (``info``), the sha256 of its sources and the shared library's bytes."""

    prefix: str
    type: str
    info: dict
    sha256: str
    data: bytes

    def __repr__(self) -> str:                # the bytes are not worth printing
        return f"CLibrary({self.prefix!r}, {self.type!r}, sha256={self.sha256[:12]})"


def _layout(family: str, prefix: str, info: dict):
    if family in BASELINES:
        from .baseline import layout
        return layout(prefix)
    if family == "linear_mpc":
        from .linear_mpc import layout
        return layout(prefix)
    from .nmpc import layout
    return layout(prefix, int(info["ref_len"]) // 12)


def wrapper(lay) -> str:
    """``<p>_sil.c``: the state's size, init, free and one step on flat arrays (``in`` as a
    harness input line, ``out`` as its output line), through the harness's own call."""
    p = lay.prefix
    return f"""/* software in the loop: {p}_step on flat arrays, for ctypes (quadsyn.export.sil) */
#include <stddef.h>
#include "{p}.h"

size_t {p}_sil_size(void) {{ return sizeof({p}_state); }}
int {p}_sil_init(void *state) {{ return {p}_init(({p}_state *)state); }}
void {p}_sil_free(void *state) {{ {p}_free(({p}_state *)state); }}

int {p}_sil_step(void *state, const double *in, double *out) {{
    {p}_state *sp = ({p}_state *)state;
    int st;
#define s (*sp)
{lay.call}
#undef s
    return st;
}}
"""


def source_digest(folder: Path) -> str:
    """sha256 of the ``.c`` and ``.h`` files under ``folder`` (relative paths and bytes)."""
    h = hashlib.sha256()
    for f in sorted(p for p in Path(folder).rglob("*") if p.suffix in (".c", ".h")):
        rel = f.relative_to(folder).as_posix()
        if rel in ("harness.c",):
            continue
        h.update(rel.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def _compiler() -> str:
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        raise RecipeError("implementation: c needs a C compiler (cc or $CC), none was found")
    return cc


def _compile(folder: Path, lay, out: Path) -> None:
    """Compile the export in ``folder`` (its sources, ``daqp/`` with DAQP's flags, the wrapper)
    into the shared library ``out``."""
    from .daqp_copy import DAQP_CFLAGS
    cc, objs = _compiler(), []
    own = [f for f in sorted(folder.glob("*.c")) if f.name != "harness.c"]
    jobs = [(f, SOURCE_FLAGS) for f in own] + \
        [(f, tuple(DAQP_CFLAGS.split())) for f in sorted((folder / "daqp").glob("*.c"))]
    for src, flags in jobs:
        obj = src.with_suffix(".o")
        _run([cc, *flags, "-fPIC", "-I", str(folder), "-c", str(src), "-o", str(obj)], src)
        objs.append(str(obj))
    _run([cc, "-shared", *objs, "-o", str(out), "-lm"], out)


def _run(cmd: list, what: Path) -> None:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RecipeError(f"implementation: c: compiling {what.name} failed: "
                          f"{proc.stderr.strip()[:300]}")


def library_path(lib: CLibrary) -> Path:
    """Where ``lib`` lives in this machine's cache: ``<cache>/sil/<prefix>_<sha>.so``."""
    return cache_dir() / "sil" / f"{lib.prefix}_{lib.sha256[:32]}.so"


def _locked_write(path: Path, make) -> None:
    """Create ``path`` once by ``make(tmp_path)`` under a file lock, by an atomic rename."""
    if path.parent not in _swept:             # a killed compile's folder: removed once
        _swept.add(path.parent)
        _remove_stale_builds(path.parent)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path.with_suffix(".lock"), "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            if path.is_file():
                return
            with tempfile.TemporaryDirectory(prefix=f".build-sil-{os.getpid()}-",
                                             dir=path.parent) as tmp:
                mark_made(Path(tmp))              # what lets a later start remove it
                part = Path(tmp) / path.name
                make(part)
                os.replace(part, path)
    except OSError as exc:
        raise _cache_fault(exc, path.parent) from None


def c_library(name: str, art: dict) -> CLibrary:
    """The compiled C step of controller ``name`` (its read artifact ``art``); a family with no
    export raises :class:`RecipeError`."""
    from ..controllers.artifact import artifact_family, build_controller
    family = artifact_family(art, name)
    if family.export is None:
        from . import exportable
        raise RecipeError(f"controller {name}: type {family.type!r} has no C export "
                          f"(exportable: {', '.join(exportable())}); fly it with "
                          "implementation: python")
    ctrl = build_controller(name, art, checked=True)
    with tempfile.TemporaryDirectory(prefix="quadsyn-sil-") as tmp:
        folder = Path(tmp)
        info = family.export(art, ctrl, folder)
        lay = _layout(family.type, info["prefix"], info)
        (folder / f"{lay.prefix}_sil.c").write_text(wrapper(lay))
        sha = source_digest(folder)
        lib = CLibrary(info["prefix"], family.type, info, sha, b"")
        path = library_path(lib)
        if not path.is_file():
            _locked_write(path, lambda part: _compile(folder, lay, part))
    return CLibrary(lib.prefix, lib.type, info, sha, path.read_bytes())


def installed(lib: CLibrary) -> Path:
    """``lib``'s shared library in this machine's cache, written from its bytes when absent
    (a sweep worker's first draw; the sweep checked the bytes it shipped by their sha256)."""
    path = library_path(lib)
    if not path.is_file():
        _locked_write(path, lambda part: part.write_bytes(lib.data))
    return path


class CController:
    """The exported C step of ``lib`` flown as a controller (see the module docstring);
    ``python``: the Python controller of the same artifact, read for its constants (period,
    delays, the reference sample times), never stepped."""

    implementation = "c"

    def __init__(self, python, lib: CLibrary):
        self.name, self.level, self.period = python.name, python.level, python.period
        self._py, self.lib = python, lib
        self._lay = _layout(lib.type, lib.prefix, lib.info)
        so = ctypes.CDLL(str(installed(lib)))
        p = lib.prefix
        size = getattr(so, f"{p}_sil_size")
        size.restype = ctypes.c_size_t
        self._init, self._free = getattr(so, f"{p}_sil_init"), getattr(so, f"{p}_sil_free")
        self._step = getattr(so, f"{p}_sil_step")
        vp, dp = ctypes.c_void_p, ctypes.POINTER(ctypes.c_double)
        self._init.argtypes = self._free.argtypes = [vp]
        self._step.argtypes = [vp, dp, dp]
        self._so = so                                      # kept loaded with the controller
        self._state = (ctypes.c_double * (size() // 8 + 1))()  # double-aligned
        self._in = np.zeros(self._lay.inputs)
        self._out = np.zeros(self._lay.n_out)
        self._u_prev = np.zeros(4)
        self._inited = False
        self.diagnostics: dict = {}
        self.reset()

    def reset(self) -> None:
        """Back to the state after ``<p>_init``; ``u_prev`` zeros."""
        if self._inited:
            self._free(self._state)
        st = self._init(self._state)
        if st:
            raise RuntimeError(f"{self.lib.prefix}_init failed ({st})")
        self._inited = True
        self._u_prev[:] = 0.0
        self.diagnostics = {}

    def __del__(self):
        if getattr(self, "_inited", False):
            self._free(self._state)
            self._inited = False

    def _inputs(self, t: float, x, ref) -> np.ndarray:
        kind, py = self.lib.type, self._py
        if kind == "linear_mpc":
            p, _, _ = ref.eval(t)
            return np.concatenate([np.asarray(x, float), np.asarray(p, float).ravel()[:4]])
        P, dP, ddP = ref.eval(t + (py.tau if kind in BASELINES else py.sample_dt))
        return np.concatenate([np.asarray(x, float), np.ravel(P), np.ravel(dP), np.ravel(ddP),
                               self._u_prev])

    def __call__(self, t: float, x, ref) -> np.ndarray:
        self._in[:] = self._inputs(t, x, ref)
        dp = ctypes.POINTER(ctypes.c_double)
        tic = time.perf_counter()
        st = self._step(self._state, self._in.ctypes.data_as(dp), self._out.ctypes.data_as(dp))
        elapsed = time.perf_counter() - tic
        if st < 0:
            raise FloatingPointError(f"{self.lib.prefix}_step failed ({st})")
        u = self._out[:4].copy()
        self.diagnostics = self._diagnostics(elapsed, u)
        self._u_prev[:] = u
        return u

    def _diagnostics(self, elapsed: float, u: np.ndarray) -> dict:
        """The step's diagnostics from its outputs (the NMPC's ``lyapunov_active``,
        ``late``: not reported by the C step, left out)."""
        o, kind = self._out, self.lib.type
        if kind in BASELINES:
            return {"solve_time_s": 0.0, "status": "closed_form", "fallback": False,
                    "iterations": 0}
        if kind == "linear_mpc":
            from .linear_mpc import STATUS
            names = {v: k for k, v in STATUS.items()}
            sub = [names[int(v)] for v in o[8:12]]
            status = "failed" if "failed" in sub else "relaxed" if "relaxed" in sub \
                else "solved"
            return {"solve_time_s": elapsed, "status": status, "fallback": status == "failed",
                    "iterations": -1}
        from .nmpc import FALLBACK
        fallback = int(o[4]) == FALLBACK
        py = self._py
        lo, hi = py.u_min, py.u_max                 # the box the step saw, as Python's _box
        if py.du_max is not None:
            lo = np.maximum(lo, self._u_prev - py.du_max)
            hi = np.minimum(hi, self._u_prev + py.du_max)
        return {"solve_time_s": elapsed, "status": "over_budget" if fallback else "solved",
                "fallback": fallback, "iterations": int(o[6]),
                "lyapunov_relaxed": bool(o[5]),
                "input_saturated": bool((u <= lo + 1e-9).any() or (u >= hi - 1e-9).any())}
