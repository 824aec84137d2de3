import subprocess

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
