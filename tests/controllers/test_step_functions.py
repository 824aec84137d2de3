"""One definition, two paths: the laws of laws.py evaluated in CasADi (lib=ca, what the compiled
steps run) against their numpy path (lib=np), alone and assembled into the controllers' steps."""

import casadi as ca
import numpy as np
import pytest

from quadsyn.controllers import laws
from quadsyn.controllers.baseline import DynamicCompensationController, KinematicController
from quadsyn.controllers.lyapunov_nmpc_controller import LyapunovNMPC, feedforward
from quadsyn.controllers.nmpc_ocp import pack_params
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.references import Lissajous
from quadsyn.synthetic import TRUE_PARAMS

MODEL = VelocityModel(TRUE_PARAMS, [0.215, 0.225, 0.157, 0.091])
TABLE2 = Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0])
K1, K2 = np.ones(4), np.array([2.0, 2, 2, 10])
AUX = dict(auxiliary="dyn", gamma=np.array([1.0, 2, 1, 0.5]), rho=0.1, K1=K1, K2=K2,
           K3=np.full(4, 1.5), K4=np.full(4, 0.8))
NMPC = dict(horizon_s=1.0, steps=20, Q=[2, 2, 2, 10], R=[0.1] * 4, u_min=[-3.5, -3.5, -3, -11.5],
            u_max=[3.5, 3.5, 3, 11.5], du_max=[0.5, 0.5, 0.5, 2], lyapunov=AUX)


def _casadi(fn, *arrays, n_out=1):
    """Evaluate ``fn(*symbols, lib=ca)`` on numpy (4,) arrays through a CasADi Function."""
    syms = [ca.SX.sym(f"a{i}", 4) for i in range(len(arrays))]
    out = fn(*syms)
    out = out if isinstance(out, tuple) else (out,)
    vals = [np.array(v).ravel() for v in ca.Function("f", syms, list(out)).call(list(arrays))]
    return vals if n_out > 1 else vals[0]


@pytest.mark.parametrize("offsets", [(0.0, 0.0), (0.2, -0.1)])
def test_each_law_in_casadi_matches_its_numpy_path(offsets):
    rng = np.random.default_rng(7)
    eta, mu, p, dp, ddp, mc, dmc = (rng.normal(size=4) for _ in range(7))
    g3, g4, gam = rng.uniform(0.5, 2, (3, 4))
    m, c = MODEL.M_diagonal, MODEL.C_diagonal
    cases = [
        (lambda *a, lib=np: laws.kinematic_law(*a, K1, K2, *offsets, lib=lib), (eta, p, dp), 1),
        (lambda *a, lib=np: laws.kinematic_law_rate(*a, K1, K2, *offsets, lib=lib),
         (eta, mu, p, dp, ddp), 2),
        (lambda *a, lib=np: laws.dynamic_compensation_law(*a, g3, g4, m, c, lib=lib),
         (mu, mc, dmc), 1),
        (lambda *a, lib=np: laws.feedforward(m, c, *a, lib=lib), (p, dp, ddp), 1),
        (lambda *a, lib=np: laws.lyapunov_halfspace(*a, g3, g4, gam, 0.2, m, c, lib=lib),
         (mu, mc, dmc), 3),
    ]
    for fn, args, n_out in cases:
        ref = fn(*args)
        got = _casadi(lambda *s, fn=fn: fn(*s, lib=ca), *args, n_out=n_out)
        if n_out == 1:
            np.testing.assert_allclose(got, ref, rtol=1e-14, atol=1e-14)
        else:
            for g, r in zip(got, ref):
                np.testing.assert_allclose(g, np.ravel(r), rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("predict", [True, False])
@pytest.mark.parametrize("cls", [KinematicController, DynamicCompensationController])
def test_step_function_matches_the_numpy_laws(cls, predict):
    # the CasADi step function (hot path) against the numpy laws of laws.py on the same inputs
    model = MODEL
    args = (K1, K2) if cls is KinematicController else (K1, K2, np.full(4, 1.5), np.full(4, 0.8))
    fast, ref = cls("a", model, *args, predict=predict), cls("b", model, *args, predict=predict)
    ref._step = None
    rng = np.random.default_rng(4)
    for k in range(5):
        x, t = rng.normal(size=8), 0.3 * k
        u_fast, u_ref = fast(t, x, TABLE2), ref(t, x, TABLE2)
        np.testing.assert_allclose(u_fast, u_ref, atol=1e-12)
        np.testing.assert_allclose(fast.history, ref.history, atol=1e-12)


@pytest.mark.parametrize("model", [MODEL, VelocityModel(TRUE_PARAMS)], ids=["delayed", "no-delay"])
@pytest.mark.parametrize("input_cost", ["feedforward", "absolute"])
def test_compiled_step_data_matches_the_python_reference(input_cost, model):
    # the compiled per-step function against _lyapunov, feedforward and pack_params in numpy
    ctrl = LyapunovNMPC("nmpc", model, **NMPC, input_cost=input_cost)
    rng = np.random.default_rng(3)
    for _ in range(3):
        x, t = rng.normal(size=8), rng.uniform(0, 20)
        ctrl.history[:] = rng.normal(size=ctrl.history.shape)
        for buf, v in zip(ctrl._ref_buf, TABLE2.eval(t + ctrl.sample_dt)):
            buf[:] = v
        ctrl._x_buf[:] = x
        assert ctrl._step_data() == 0
        a, b, u_aux = ctrl._lyapunov(t, x, TABLE2)
        u_ref = np.zeros((20, 4))
        if input_cost == "feedforward":
            p, dp, ddp = TABLE2.eval((t + ctrl._input_dt).ravel())
            u_ref = feedforward(model, p, dp, ddp).reshape(20, 4, 4)[:, range(4), range(4)]
        eta_d = TABLE2.eval(t + ctrl._node_dt)[0]
        params = pack_params(x, ctrl.history[:ctrl.layout["n_hist"]], eta_d, u_ref, a)
        np.testing.assert_allclose(ctrl._params, params, atol=1e-12)
        np.testing.assert_allclose([ctrl._b[0], *ctrl._u_aux], [b, *u_aux], atol=1e-12)
