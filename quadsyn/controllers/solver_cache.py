"""Generated-C solvers compiled once and cached by a hash of the problem.

``compiled(fn, key)`` returns a CasADi Function equivalent to ``fn``: its C code is generated,
compiled with the system C compiler into ``<cache>/<name>_<hash>.so`` and loaded with
``casadi.external``. The hash covers ``key`` (what defines the problem), the CasADi version and
the function's own serialized expression graph, so a second run of the same recipe loads the
library without compiling, and a change to the code that builds the function never loads a
stale one. The cache folder is ``$QUADSYN_CACHE`` or ``~/.cache/quadsyn``. Concurrent compiles
of one library take a file lock (one compiles, the others load its result); the library appears
by an atomic rename, and the build folder of a killed compile is removed by the next process
that uses the cache.
Without a C compiler the in-process Function is returned (same results, slower), with a warning.
``bind(fn, ins, outs)`` evaluates a Function on fixed numpy buffers, without a conversion per
call: how every controller's hot path calls CasADi.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

from .. import progress
from ..artifacts import made_mark, mark_made

BUILD_PREFIX = ".build-"
_swept: set[Path] = set()          # cache folders this process has cleared of killed builds


def cache_dir() -> Path:
    """``$QUADSYN_CACHE`` (set and not empty: an empty value is unset, never the working
    folder), else ``~/.cache/quadsyn``."""
    env = os.environ.get("QUADSYN_CACHE", "")
    return Path(env) if env.strip() else Path.home() / ".cache" / "quadsyn"


def _cache_fault(exc: OSError, folder: Path):
    from ..errors import environment_fault
    where = ("QUADSYN_CACHE=" if os.environ.get("QUADSYN_CACHE", "").strip() else "") + \
        str(folder)
    return environment_fault(exc, "use it as the compiled-solver cache", where,
                             "set QUADSYN_CACHE to a writable folder (or unset it for "
                             "~/.cache/quadsyn)")


def problem_hash(key: dict, fn: ca.Function | None = None) -> str:
    blob = json.dumps({"key": key, "casadi": ca.__version__}, sort_keys=True, default=str)
    h = hashlib.sha256(blob.encode())
    if fn is not None:
        h.update(fn.serialize().encode())
    return h.hexdigest()[:16]


def compiled(fn: ca.Function, key: dict, flags: tuple[str, ...] = ("-O2",)) -> ca.Function:
    """``fn`` as compiled C, from the cache when the same problem was compiled before."""
    name = fn.name()
    path = cache_dir() / f"{name}_{problem_hash(key, fn)}.so"
    if path.parent not in _swept:                   # once per process, compiling or not
        _swept.add(path.parent)
        _remove_stale_builds(path.parent)
    if not path.is_file():
        cc = shutil.which(os.environ.get("CC", "gcc")) or shutil.which("cc")
        if cc is None:
            warnings.warn(f"no C compiler found: {name} runs in CasADi's virtual machine "
                          "(slower)", RuntimeWarning, stacklevel=2)
            return fn
        try:
            if path.parent.exists() and not path.parent.is_dir():
                raise NotADirectoryError(20, "Not a directory", str(path.parent))
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path.with_suffix(".lock"), "w") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX)        # one compile per library; others wait
                if not path.is_file():
                    with progress.compiling(name):
                        if not _build(fn, name, cc, flags, path):
                            return fn
        except OSError as exc:
            raise _cache_fault(exc, path.parent) from None
    return ca.external(name, str(path))


def _build(fn: ca.Function, name: str, cc: str, flags: tuple[str, ...], path: Path) -> bool:
    """Generate and compile ``fn`` into ``path`` through a build folder marked with our pid."""
    with tempfile.TemporaryDirectory(prefix=f"{BUILD_PREFIX}{os.getpid()}-",
                                     dir=path.parent) as tmp:
        mark_made(Path(tmp))                        # what lets a later start remove it
        src = Path(tmp) / f"{name}.c"
        cwd = os.getcwd()
        try:
            os.chdir(tmp)                           # casadi writes the file into the cwd
            fn.generate(src.name, {"with_header": False})
        finally:
            os.chdir(cwd)
        lib = Path(tmp) / f"{name}.so"
        proc = subprocess.run([cc, *flags, "-fPIC", "-shared", str(src), "-o", str(lib),
                               "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            warnings.warn(f"compiling {name} failed ({proc.stderr.strip()[:200]}); "
                          "running it in CasADi's virtual machine", RuntimeWarning,
                          stacklevel=3)
            return False
        os.replace(lib, path)                       # atomic: a half-written library never shows
    return True


def _remove_stale_builds(folder: Path) -> None:
    """Build folders of compiles that were killed are removed: only those carrying the mark
    this module writes into each one it makes, naming the folder, whose pid is gone."""
    if not folder.is_dir():
        return
    for p in folder.glob(f"{BUILD_PREFIX}*"):
        mark = made_mark(p) if p.is_dir() and not p.is_symlink() else None
        if mark is None:
            continue
        try:
            os.kill(mark["pid"], 0)
        except ProcessLookupError:
            shutil.rmtree(p, ignore_errors=True)
        except (PermissionError, OverflowError):
            pass


def bind(fn: ca.Function, ins: list, outs: list):
    """A zero-copy evaluator of ``fn`` on fixed numpy buffers; returns its call (0 = success).

    ``ins`` and ``outs`` are float64 arrays holding each input and output densely, column-major
    (a C-ordered (n, m) array is the (m, n) CasADi matrix); they must stay alive and in place.
    """
    buf, trigger = fn.buffer()
    for i, a in enumerate(ins):
        buf.set_arg(i, memoryview(a))
    for i, a in enumerate(outs):
        buf.set_res(i, memoryview(a))

    def call():
        trigger()
        return buf.ret()
    call.buffer = buf                 # keep the buffer alive with the closure
    return call
