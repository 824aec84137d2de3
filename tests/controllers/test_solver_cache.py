import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

from quadsyn.controllers import solver_cache


def test_compiled_once_then_loaded_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("QUADSYN_CACHE", str(tmp_path))
    x = ca.SX.sym("x", 2)
    fn = ca.Function("tiny", [x], [ca.sin(x) * x[0]])
    first = solver_cache.compiled(fn, {"case": 1})
    libs = list(tmp_path.glob("tiny_*.so"))
    assert len(libs) == 1
    np.testing.assert_allclose(np.array(first([0.5, 2.0])).ravel(),
                               np.sin([0.5, 2.0]) * 0.5)

    def no_compiler(*a, **k):
        raise AssertionError("compiled again")
    monkeypatch.setattr(subprocess, "run", no_compiler)
    second = solver_cache.compiled(fn, {"case": 1})          # same problem: loaded, not built
    np.testing.assert_allclose(np.array(second([1.0, 1.0])).ravel(), np.sin([1.0, 1.0]))
    with pytest.raises(AssertionError, match="compiled again"):
        solver_cache.compiled(fn, {"case": 2})               # another problem hashes elsewhere


def _killed_build(cache, pid: str, nonce: str):
    """The build folder a compile of process ``pid`` leaves when it is killed: made by quadsyn
    with its mark (the pid and the folder's own name), as ``solver_cache`` makes it."""
    import json

    from quadsyn.artifacts import STAGING
    folder = cache / f"{solver_cache.BUILD_PREFIX}{pid}-{nonce}"
    folder.mkdir()
    (folder / STAGING).write_text(json.dumps({"tool": "quadsyn", "pid": int(pid),
                                              "nonce": folder.name}))
    return folder


def test_a_killed_compile_leaves_nothing_after_the_next_one(tmp_path, monkeypatch):
    monkeypatch.setenv("QUADSYN_CACHE", str(tmp_path))
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    stale = _killed_build(tmp_path, dead, "abc")
    (stale / "half.c").write_text("int x")
    lookalike = tmp_path / f"{solver_cache.BUILD_PREFIX}{dead}-mine"    # no mark: not ours
    lookalike.mkdir()
    x = ca.SX.sym("x")
    solver_cache.compiled(ca.Function("tiny3", [x], [2 * x]), {"case": 3})
    assert not stale.exists() and lookalike.is_dir()
    lookalike.rmdir()
    assert [p.suffix for p in sorted(tmp_path.iterdir())] == [".lock", ".so"]


def test_concurrent_compiles_of_one_library_give_one_library(tmp_path):
    code = ("import casadi as ca, sys; from quadsyn.controllers import solver_cache as s; "
            "x = ca.SX.sym('x'); f = s.compiled(ca.Function('tiny4', [x], [x * x]), {'c': 4}); "
            "print(float(f(3.0)))")
    env = {**__import__("os").environ, "QUADSYN_CACHE": str(tmp_path)}
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                              env=env) for _ in range(3)]
    outs = [p.communicate()[0].strip() for p in procs]
    assert outs == ["9.0"] * 3
    assert len(list(tmp_path.glob("tiny4_*.so"))) == 1
    assert not list(tmp_path.glob(f"{solver_cache.BUILD_PREFIX}*"))


def test_a_killed_compile_is_removed_by_the_next_process_even_without_a_compile(tmp_path,
                                                                                monkeypatch):
    monkeypatch.setenv("QUADSYN_CACHE", str(tmp_path))
    x = ca.SX.sym("x")
    fn = ca.Function("tiny4", [x], [3 * x])
    solver_cache.compiled(fn, {"case": 4})
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    stale = _killed_build(tmp_path, dead, "xyz")
    (stale / "other.c").write_text("int x")          # a kill while compiling another library
    monkeypatch.setattr(solver_cache, "_swept", set())   # as in a new process

    def no_compiler(*a, **k):
        raise AssertionError("compiled again")
    monkeypatch.setattr(subprocess, "run", no_compiler)
    loaded = solver_cache.compiled(fn, {"case": 4})          # cached: loaded, not built
    assert float(loaded(2.0)) == 6.0
    assert not stale.exists()
