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


def test_hold_pieces_hand_values():
    # commands at 0, 1, 2; input 0 delayed 0.25 s, input 1 0.5 s: on [1, 2] command 1 reaches
    # input 0 at 1.25 and input 1 at 1.5; before that both still see command 0
    from quadsyn.sim.rk4 import hold_pieces
    pieces = hold_pieces(np.array([0.0, 1.0, 2.0]), [0.25, 0.5], 1.0, 2.0)
    assert [(s, e) for s, e, _ in pieces] == [(1.0, 1.25), (1.25, 1.5), (1.5, 2.0)]
    assert [idx.tolist() for *_, idx in pieces] == [[0, 0], [1, 0], [1, 1]]
    # before the first command: index -1
    assert [idx.tolist() for *_, idx in hold_pieces(np.array([0.0]), [0.25], 0.0, 1.0)] == \
        [[-1], [0]]


def test_ocp_interval_split_hand_values():
    # h = 0.05, delays (0.21, 0.21, 0.15, 0.08): the commands sent 4, 4, 3 and 1 intervals before
    # arrive 0.01, 0.01, 0 (exact multiple) and 0.03 s into every interval
    from quadsyn.controllers.nmpc_ocp import interval_pieces
    pieces, lead = interval_pieces(0.05, [0.21, 0.21, 0.15, 0.08])
    assert lead.tolist() == [-4, -4, -3, -1]
    np.testing.assert_allclose([(s, e) for s, e, _ in pieces],
                               [(0, 0.01), (0.01, 0.03), (0.03, 0.05)], atol=1e-15)
    assert [lag.tolist() for *_, lag in pieces] == [[1, 1, 0, 1], [0, 0, 0, 1], [0, 0, 0, 0]]


def test_one_rk4_step_on_numpy_and_casadi():
    import casadi as ca
    f = lambda x, u: ca.vertcat(x[1], -ca.sin(x[0]) + u) if isinstance(x, ca.SX) \
        else np.array([x[1], -np.sin(x[0]) + u])  # noqa: E731
    xs, us, hs = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("h")
    F = ca.Function("F", [xs, us, hs], [rk4_step(f, xs, us, hs, 3)])
    x = np.array([0.3, -0.2])
    np.testing.assert_array_equal(np.array(F(x, 0.1, 0.2)).ravel(), rk4_step(f, x, 0.1, 0.2, 3))
