import numpy as np

from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.identify.second_order import simulate_axis2
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.rk4 import simulate_open_loop
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS, synthetic_log

J2 = np.array([0.03, 0.02, 0.03, 0.015])       # u_l oscillatory (m^2 < 4 j c), the rest real


def test_exact_free_run_matches_rk4_of_the_plant():
    model = VelocityModel(TRUE_PARAMS, TRUE_DELAY, structure="second_order", j2=J2)
    assert TRUE_PARAMS[0] ** 2 < 4 * J2[0] * TRUE_PARAMS[8]
    log = synthetic_log(duration_s=20, seed=1, model=model)
    pairs = ((0, 8), (2, 10), (4, 12), (7, 17))
    exact = np.column_stack([simulate_axis2(log, i, J2[i], TRUE_PARAMS[a], TRUE_PARAMS[b],
                                            TRUE_DELAY[i], ydot0=0.0)
                             for i, (a, b) in enumerate(pairs)])
    x0 = np.concatenate([log.mu[0], np.zeros(4)])
    f = lambda x, u: model.f(np.concatenate([np.zeros(4), x]), u)[4:]  # noqa: E731
    t = np.union1d(log.t, np.linspace(0, log.t[-1], 20 * log.n))   # fine RK4: second method
    ref = np.vstack([log.mu_ref[np.searchsorted(log.t, tk, side="right") - 1] for tk in t])
    rk = simulate_open_loop(f, x0, t, ref, model.delay_s, substeps=2)[:, :4]
    at = np.searchsorted(t, log.t)
    np.testing.assert_allclose(exact, rk[at], atol=1e-3)


def test_second_order_structure_is_recovered_and_stated():
    model = VelocityModel(TRUE_PARAMS, TRUE_DELAY, structure="second_order", j2=J2)
    logs = [synthetic_log(f"s{s}", duration_s=60, seed=s, model=model, rate_hz=100)
            for s in (1, 2)]
    r = identify(logs, IdentifyOptions(structure="second_order"))
    np.testing.assert_allclose(r.model.j2, J2, rtol=0.05)
    np.testing.assert_allclose(r.model.params, TRUE_PARAMS, atol=0.01)
    np.testing.assert_allclose(r.model.delay_s, TRUE_DELAY, atol=0.02)
    doc = r.model.to_dict()
    assert doc["structure"] == "second_order" and set(doc["J2"]) == {"u_l", "u_m", "u_n", "omega"}
    red = r.model.first_order()
    extra = r.model.j2 / r.model.M_diagonal           # T = J2 / m per axis
    np.testing.assert_allclose(red.delay_s, r.model.delay_s + extra)
    back = VelocityModel.from_dict(doc)
    np.testing.assert_allclose(back.j2, r.model.j2)
    from quadsyn.sim.plants import initial_state
    assert len(initial_state("model", {"eta": [0, 0, 1, 0]}, "k", back)) == 12
    assert len(initial_state("model", {"eta": [0, 0, 1, 0]}, "k", red)) == 8
