"""Tests of H-representation polytopes."""

import numpy as np

from quadsyn.sets.polytope import Polytope


def test_box_vertices_volume_and_support():
    P = Polytope.box([-1, -2, 0], [1, 2, 3])
    V = P.vertices()
    assert V.shape == (8, 3)
    np.testing.assert_allclose(sorted(map(tuple, np.round(V, 12))),
                               sorted((a, b, c) for a in (-1, 1) for b in (-2, 2) for c in (0, 3)))
    np.testing.assert_allclose(P.volume(), 2 * 4 * 3)
    np.testing.assert_allclose(P.support([1, 1, 1]), 6)


def test_redundant_rows_are_removed_by_lp():
    A = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, 0]], float)
    b = np.array([1, 1, 1, 1, 5, 2])            # x + y <= 5 and x <= 2 never bind
    M = Polytope(A, b).minimal()
    assert M.n_rows == 4
    assert Polytope.box([-1, -1], [1, 1]).subset_of(M)[0] and M.subset_of(
        Polytope.box([-1, -1], [1, 1]))[0]


def test_chebyshev_centre_of_a_triangle_and_emptiness():
    # right triangle x, y >= 0, x + y <= 1: inradius (2 - sqrt 2) / 2
    P = Polytope([[-1, 0], [0, -1], [1, 1]], [0, 0, 1])
    c, r = P.chebyshev()
    np.testing.assert_allclose(r, (2 - np.sqrt(2)) / 2, rtol=1e-9)
    np.testing.assert_allclose(c, [r, r], rtol=1e-9)
    assert Polytope([[1.0], [-1.0]], [-1, 0.5]).is_empty()      # x <= -1 and x >= -0.5


def test_projection_of_a_cube_is_a_square_and_containment():
    P = Polytope.box([-1, -1, -1], [1, 1, 1])
    proj = P.projection((0, 2))
    assert proj.shape == (4, 2)
    assert P.contains([0.5, 0.5, 0.5]) and not P.contains([1.5, 0, 0])
    assert P.contains(np.array([[0, 0, 0], [2, 0, 0]])).tolist() == [True, False]


def test_support_of_an_unbounded_direction_that_highs_calls_infeasible():
    # a slab in 4-D that holds the origin: HiGHS's presolve answers "infeasible" for the
    # unbounded LP max x_4; support must confirm feasibility and return +inf, not -inf
    A = np.array([[0, 1, 0, 0], [0, -1, 0, 0], [-0.1447859, -0.93237585, -0.24746636, -0.22016523],
                  [0.1447859, 0.93237585, 0.24746636, 0.22016523]])
    P = Polytope(A, [0.0314, 0.0314, 0.4947, 0.4947])
    assert P.support([0, 0, 0, 1.0]) == np.inf
    assert not P.is_bounded()
    assert Polytope.box([0, 0], [1, 1]).intersect(Polytope([[1, 0]], [-1])).support([1, 0]) \
        == -np.inf                                  # a really empty set stays -inf
