"""The per-step CasADi functions against the numpy laws they replace on the hot path."""

import numpy as np
import pytest

from quadsyn.controllers.baseline import DynamicCompensationController, KinematicController
from quadsyn.controllers.lyapunov_nmpc import LyapunovNMPC, feedforward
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
        for buf, v in zip(ctrl._ref_buf, TABLE2.eval(t + ctrl._sample_dt)):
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
