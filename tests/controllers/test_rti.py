import casadi as ca
import numpy as np

from quadsyn.controllers.lyapunov_nmpc_controller import LyapunovNMPC
from quadsyn.controllers.nmpc_ocp import OcpSpec, build_ocp
from quadsyn.controllers.rti import condense, condense_gradient
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.references import Lissajous
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

MODEL = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
TABLE2 = Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0])
AUX = dict(auxiliary="dyn", gamma=np.ones(4), rho=0.0, K1=np.ones(4),
           K2=np.array([2.0, 2, 2, 10]), K3=np.ones(4), K4=np.ones(4))
BASE = dict(horizon_s=1.0, steps=20, Q=[2, 2, 2, 10], R=[0.1] * 4,
            u_min=[-3.5, -3.5, -3, -11.5], u_max=[3.5, 3.5, 3, 11.5], du_max=[0.5, 0.5, 0.5, 2],
            lyapunov=AUX)


def test_adjoint_gradient_and_forward_prediction_match_the_dense_condensing():
    spec = OcpSpec(6, 0.1, (2.0, 2, 2, 10), (0.1,) * 4, (3.0, 3, 3, 10))
    nlp, layout = build_ocp(MODEL, spec, sym=ca.MX)
    rng = np.random.default_rng(3)
    w = rng.normal(size=layout["n_w"]) * 0.5
    p = rng.normal(size=layout["n_p"])
    H, g, E, e = (np.array(v) for v in condense(nlp, layout)(w, p))
    grad, pred = condense_gradient(nlp, layout)
    g2, e2, J = (np.array(v) for v in grad(w, p))
    dU = rng.normal(size=4 * spec.N)
    d = np.array(pred(ca.DM(pred.sparsity_in(0), J.ravel()), dU)).ravel()
    # J: the nonzeros of the gaps' Jacobian (the MX graph's own, not expanded)
    Jg = ca.Function("J", [nlp["x"], nlp["p"]], [ca.jacobian(nlp["g"][:layout["n_gap"]],
                                                             nlp["x"])])(w, p)
    np.testing.assert_allclose(J.ravel(), np.array(Jg.nonzeros()), atol=1e-12)
    np.testing.assert_allclose(g2.ravel(), g.ravel(), atol=1e-10)
    np.testing.assert_allclose(e2.ravel(), e.ravel(), atol=1e-12)
    np.testing.assert_allclose(d, E @ dU, atol=1e-10)
    np.testing.assert_allclose(H, H.T, atol=1e-10)
    assert np.linalg.eigvalsh(H).min() > 0.1 - 1e-9                 # H_c >= H_U = 2 R


def _converge(refresh, n=40):
    """RTI steps on one frozen problem (the state and reference of t = 2 s) from a perturbed
    guess; returns the last iterate and how often H_c was condensed afresh."""
    ctrl = LyapunovNMPC("nmpc", MODEL, hessian_refresh=refresh, **BASE)
    x = np.array([5.4, 3.3, 8.8, 0.05, 0.08, -1.4, -0.1, -0.15])
    u_prev = ctrl.history[0].copy()
    ctrl(2.0, x, TABLE2)                          # fills params and bounds for t = 2 s
    s = ctrl._solver
    full = s._full
    count = [0]

    def counted():
        count[0] += 1
        return full()
    s._full = counted
    s.reset()
    w = ctrl._w.copy()
    w[ctrl._nX:] += np.random.default_rng(0).normal(size=4 * ctrl.N) * 0.05
    for _ in range(n):
        w_new, ok = s.step(w, ctrl._params, ctrl._lbx_k, ctrl._ubx_k, ctrl.lbg, ctrl.ubg,
                           ctrl._a, u_prev)
        assert ok
        w = w_new.copy()
    return w, count[0]


def test_a_kept_hessian_iterates_to_the_same_solution_as_gauss_newton():
    w_gn, n_gn = _converge(1)
    w_kept, n_kept = _converge(1000)
    assert n_gn == 40 and n_kept == 1           # H_c condensed every step / once
    assert np.abs(w_kept - w_gn).max() < 1e-7
