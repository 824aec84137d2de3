"""The cold-start guess of the Lyapunov NMPC: the auxiliary law flown on the OCP's model."""

import numpy as np

from quadsyn.controllers.laws import dynamic_compensation_law, kinematic_law_rate
from quadsyn.controllers.lyapunov_nmpc_controller import LyapunovNMPC
from quadsyn.controllers.nmpc_ocp import OcpSpec, simulate_ocp_model
from quadsyn.controllers.warm_start import AuxiliaryRollout, CompiledRollout
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.references import Lissajous
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

MODEL = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
REF = Lissajous([3, 3, 1.5, 0.4], [0.4, 0.8, 0.2, 0.3], [3, 0, 8, 0])
GAINS = (np.ones(4), np.array([2.0, 2, 2, 10]), np.ones(4), np.ones(4))
LO, HI, DU = np.array([-3.5, -3.5, -3, -11.5]), np.array([3.5, 3.5, 3, 11.5]), \
    np.array([0.5, 0.5, 0.5, 2.0])
H, N = 0.05, 20


def _case():
    spec = OcpSpec(N, H, (1,) * 4, (1,) * 4, (1,) * 4)
    nh = spec.n_hist(MODEL.delay_s)
    rng = np.random.default_rng(3)
    hist = rng.uniform(-1, 1, (nh, 4))
    x0 = np.array([1.0, -2.0, 6.5, 0.3, 0.4, -0.2, 0.1, 0.2])
    P, dP, ddP = REF.eval(np.arange(N + 1) * H)
    return spec, nh, hist, x0, P, dP, ddP


def test_rollout_closes_every_gap_and_keeps_the_limits():
    spec, nh, hist, x0, P, dP, ddP = _case()
    X, U = AuxiliaryRollout(MODEL, H, N, GAINS, LO, HI, DU).guess(x0, hist, P, dP, ddP, None)
    # the OCP's own prediction of the same inputs (its shooting-gap expressions)
    np.testing.assert_allclose(X, simulate_ocp_model(MODEL, spec, x0, hist, U), atol=1e-12)
    assert np.all(U >= LO - 1e-12) and np.all(U <= HI + 1e-12)
    steps = np.diff(np.vstack([hist[0], U]), axis=0)
    assert np.all(np.abs(steps) <= DU + 1e-12)
    # the first input is the auxiliary law at x0 and node 0, rate-limited from hist[0]
    mc, dmc = kinematic_law_rate(x0[:4], x0[4:], P[0], dP[0], ddP[0], GAINS[0], GAINS[1])
    u = dynamic_compensation_law(x0[4:], mc, dmc, GAINS[2], GAINS[3], MODEL.M_diagonal,
                                 MODEL.C_diagonal)
    np.testing.assert_allclose(U[0], np.clip(np.clip(u, hist[0] - DU, hist[0] + DU), LO, HI))
    assert np.any(np.abs(steps) >= DU - 1e-12)               # the rate limit did bind


def test_compiled_rollout_equals_numpy():
    _, nh, hist, x0, P, dP, ddP = _case()
    ff = np.random.default_rng(5).uniform(-1, 1, (N, 4))
    for gains in (GAINS, None):
        X1, U1 = AuxiliaryRollout(MODEL, H, N, gains, LO, HI, DU).guess(x0, hist, P, dP, ddP,
                                                                        ff)
        X2, U2 = CompiledRollout(MODEL, H, N, nh, gains, LO, HI, DU).guess(x0, hist, P, dP,
                                                                          ddP, ff)
        np.testing.assert_allclose(X2, X1, atol=1e-10)
        np.testing.assert_allclose(U2, U1, atol=1e-12)


def test_cold_start_from_the_rollout_converges_in_fewer_iterations_to_the_same_input():
    aux = dict(auxiliary="dyn", gamma=np.ones(4), rho=0.0, K1=GAINS[0], K2=GAINS[1],
               K3=GAINS[2], K4=GAINS[3])
    base = dict(horizon_s=1.0, steps=N, Q=[2, 2, 2, 10], R=[0.1] * 4, lyapunov=aux,
                u_min=LO, u_max=HI, du_max=DU)
    x0 = np.array([4.5, 1.0, 7.0, 0.5, 0.5, -0.5, 0.2, 0.1])
    ref = {}
    for kind, kw in (("nodes", dict(cold_start="nodes", warmup_tol=0.0)), ("rollout", {}),
                     ("ipopt", dict(solver="ipopt"))):
        c = LyapunovNMPC("n" + kind, MODEL, **base, **kw)
        ref[kind] = (c(0.0, x0, REF), c.diagnostics["iterations"], c.diagnostics["fallback"])
    assert ref["nodes"][1] == 20 and ref["rollout"][1] < 20
    assert not any(r[2] for r in ref.values())
    np.testing.assert_allclose(ref["rollout"][0], ref["ipopt"][0], atol=1e-4)
    np.testing.assert_allclose(ref["nodes"][0], ref["ipopt"][0], atol=1e-4)
