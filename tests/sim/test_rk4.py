import numpy as np
import pytest

from quadsyn.sim.rk4 import rk4_step, simulate_open_loop


def test_rk4_is_fourth_order():
    # harmonic oscillator x'' = -x from (1, 0): exact (cos t, -sin t)
    f = lambda x, u: np.array([x[1], -x[0]])  # noqa: E731
    errs = []
    for h in (0.2, 0.1, 0.05):
        x = np.array([1.0, 0.0])
        for _ in range(int(round(2.0 / h))):
            x = rk4_step(f, x, None, h)
        errs.append(np.linalg.norm(x - [np.cos(2.0), -np.sin(2.0)]))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.8) and np.all(orders < 4.2)


def test_delayed_input_split_exactly():
    # x' = u(t - 0.25), u = 1 from t = 0: x(t) = max(0, t - 0.25) regardless of the grid
    t = np.linspace(0, 1, 11)
    X = simulate_open_loop(lambda x, u: u, np.zeros(1), t, np.ones((11, 1)), np.array([0.25]))
    # before the first command arrives, the first command applies (steady start) ...
    np.testing.assert_allclose(X[:, 0], t, atol=1e-12)
    from quadsyn.sim.rk4 import DelayedHold
    hold = DelayedHold(t, np.ones((11, 1)), np.array([0.25]), before=np.zeros(1))
    x = np.zeros(1)
    for a, b in zip(t[:-1], t[1:]):
        for s, e, u in hold.pieces(a, b):
            x = rk4_step(lambda x, u: u, x, u, e - s)
    assert x[0] == pytest.approx(0.75, abs=1e-12)
