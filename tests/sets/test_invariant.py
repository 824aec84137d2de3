"""Tests of the maximal positively invariant set iteration and its checks."""

import numpy as np
import pytest

from quadsyn.errors import SynthesisError
from quadsyn.sets.invariant import invariance_by_sampling, invariance_margin_lp, max_invariant_set
from quadsyn.sets.polytope import Polytope


def test_scalar_lqr_loop_has_the_closed_form_set():
    # x+ = a x + b u, u = k x, |x| <= 1, |u| <= 0.3: Omega = {|x| <= min(1, 0.3 / |k|)}
    a, b, k = 1.2, 1.0, -0.9
    X = Polytope(np.array([[1.0], [-1.0], [k], [-k]]), [1, 1, 0.3, 0.3])
    omega, iters = max_invariant_set(np.array([[a + b * k]]), X)
    np.testing.assert_allclose(sorted(omega.vertices().ravel()), [-0.3 / 0.9, 0.3 / 0.9])
    assert iters == 0


def test_diagonal_system_matches_the_infinite_intersection():
    # Omega = {x : |c A^k x| <= 1 for all k >= 0}, checked on seeded points against k <= 200
    A = np.diag([0.5, 0.8])
    c = np.array([1.0, 1.0])
    X = Polytope(np.vstack([c, -c]), [1, 1])
    omega, iters = max_invariant_set(A, X)
    assert iters >= 1
    pts = np.random.default_rng(1).uniform(-4, 4, size=(4000, 2))
    powers = np.stack([np.linalg.matrix_power(A, k) for k in range(201)])
    closed = np.all(np.abs(np.einsum("j,kjl,nl->nk", c, powers, pts)) <= 1, axis=1)
    inside = omega.contains(pts, tol=1e-12)
    assert np.array_equal(inside, closed)
    # and it is invariant: by LPs and by sampling
    assert invariance_margin_lp(A, omega) >= -1e-12
    assert invariance_by_sampling(A, omega, 500, seed=2)["violations"] == 0


def test_a_non_invariant_set_is_detected_by_both_checks():
    th = 0.5
    A = 0.99 * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    box = Polytope.box([-1, -1], [1, 1])
    assert invariance_margin_lp(A, box) < -0.1
    assert invariance_by_sampling(A, box, 2000, seed=0)["violations"] > 0
    omega, _ = max_invariant_set(A, box)
    assert invariance_margin_lp(A, omega) >= -1e-9


def test_unstable_loop_or_empty_constraints_are_refused():
    with pytest.raises(SynthesisError, match="terminal_set.*emptied the set|did not converge"):
        max_invariant_set(np.array([[1.5]]), Polytope.box([-1], [1]), max_iter=20)
    with pytest.raises(SynthesisError, match=r"ctrl\.x: the constraints exclude the equilibrium"):
        max_invariant_set(np.eye(1) * 0.5, Polytope.box([0.1], [1]), key="ctrl.x")
    with pytest.raises(SynthesisError, match="did not converge in 5 iterations"):
        th = 0.05
        A = 0.999 * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        max_invariant_set(A, Polytope.box([-1, -10], [1, 10]), max_iter=5)
    # an unobservable mode leaves the invariant set unbounded: refused, not returned
    with pytest.raises(SynthesisError, match=r"c\.y: the invariant set is unbounded"):
        max_invariant_set(np.eye(2) * 0.5, Polytope([[1, 0], [-1, 0]], [1, 1]), key="c.y")
