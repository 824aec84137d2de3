"""The dense QP wrappers: DAQP's own API and CasADi's conic interface on hand-solved QPs."""

import numpy as np
import pytest

from quadsyn.controllers.qp_solvers import INF, ConicQP, DaqpQP, dense_qp

H = np.eye(2)
A = np.array([[1.0, 1.0]])


@pytest.mark.parametrize("make", [lambda: DaqpQP(H, A), lambda: ConicQP(H, A, "daqp"),
                                  lambda: ConicQP(H, A, "qrqp")])
def test_hand_solved_qps_then_infeasible_then_solved_again(make):
    qp = make()
    # min 1/2|z|^2 - (1, 1)'z  s.t. z1 + z2 <= 1: by symmetry z = (1/2, 1/2), multiplier 1/2
    z, lam, ok, _, _ = qp.solve(np.array([-1.0, -1.0]), [-INF] * 2, [INF] * 2, -INF, [1.0])
    assert ok
    np.testing.assert_allclose(z, [0.5, 0.5], atol=1e-9)
    assert abs(lam[2]) == pytest.approx(0.5, abs=1e-9)
    # a bound z1 <= 0.2 takes over: z = (0.2, 0.8) keeps z1 + z2 = 1 (z2 alone would go to 1)
    z, _, ok, _, _ = qp.solve(np.array([-1.0, -1.0]), [-INF] * 2, [0.2, INF], -INF, [1.0])
    assert ok
    np.testing.assert_allclose(z, [0.2, 0.8], atol=1e-9)
    # z >= 1 each and z1 + z2 <= 1: infeasible, reported, and the next QP solves from scratch
    z, _, ok, _, _ = qp.solve(np.zeros(2), [1.0, 1.0], [INF] * 2, -INF, [1.0])
    assert not ok
    z, _, ok, _, _ = qp.solve(np.array([-1.0, 3.0]), [-INF] * 2, [INF] * 2, -INF, [1.0])
    assert ok                                       # unconstrained minimum (1, -3) inside
    np.testing.assert_allclose(z, [1.0, -3.0], atol=1e-9)


def test_the_recipe_choice_picks_the_api():
    assert isinstance(dense_qp(H, A, "daqp"), DaqpQP)
    assert isinstance(dense_qp(H, A, "daqp", via_casadi=True), ConicQP)
    assert isinstance(dense_qp(H, A, "osqp"), ConicQP)
