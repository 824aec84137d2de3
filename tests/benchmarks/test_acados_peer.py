"""The acados peer of benchmarks/bench_nmpc.py: its own copy of the velocity model, and (where an
acados interpreter is given) the same OCP giving the same inputs as quadsyn's ipopt."""

import dataclasses
import importlib.util
import os
import sys
import tempfile

import casadi as ca
import numpy as np
import pytest
from helpers import ROOT

from quadsyn.models.velocity import M_INDEX, VelocityModel


def _load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def test_worker_model_is_the_velocity_model_with_offsets_and_coupling():
    """The worker writes eq. 20 without importing quadsyn: the same x_dot as VelocityModel.f
    (np.linalg.solve on M, C built by quadsyn) for all 18 parameters and nonzero offsets."""
    peer = _load("acados_peer")
    rng = np.random.default_rng(3)
    params = rng.uniform(0.1, 0.5, 18)
    params[M_INDEX] += 1.0                            # a well-conditioned M
    m = VelocityModel(params, np.zeros(4), dx=0.12, dy=-0.07)
    f = peer.velocity_f(ca, params.tolist(), m.dx, m.dy)
    for _ in range(5):
        x, u = rng.normal(size=8), rng.normal(size=4)
        np.testing.assert_allclose(np.array(f(x, u)).ravel(), m.f(x, u), rtol=0, atol=1e-12)


def test_bench_skips_acados_without_an_interpreter(monkeypatch):
    bench = _load("bench_nmpc")
    monkeypatch.delenv("QUADSYN_ACADOS_PYTHON", raising=False)
    assert bench.acados_python(None) is None
    # an interpreter without acados_template is skipped too (this one: the project's own)
    assert bench.acados_python(sys.executable) is None or \
        importlib.util.find_spec("acados_template") is not None


@pytest.mark.skipif(not os.environ.get("QUADSYN_ACADOS_PYTHON"),
                    reason="QUADSYN_ACADOS_PYTHON (an interpreter with acados) not set")
def test_acados_sqp_gives_the_inputs_of_quadsyn_ipopt():
    """acados SQP to convergence and quadsyn ipopt on the delay-free problem: u_0 within 2e-5
    at states away from the reference (input bounds and rate limits active)."""
    bench = _load("bench_nmpc")
    python = bench.acados_python(None)
    assert python is not None, "QUADSYN_ACADOS_PYTHON has no acados_template"
    from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS
    m0 = dataclasses.replace(VelocityModel(TRUE_PARAMS, TRUE_DELAY), delay_s=np.zeros(4))
    rng = np.random.default_rng(5)
    states = [(float(t), bench.X0 + rng.normal(scale=0.5, size=8), rng.uniform(-0.5, 0.5, 4))
              for t in (0.0, 1.3, 4.1)]
    with tempfile.TemporaryDirectory() as d:
        peer = bench.AcadosPeer(python, m0, 20, 0.05, d)
        try:
            du, dp = bench.agreement(peer, m0, states)
        finally:
            peer.close()
    assert dp == 0.0
    assert du < 2e-5
