"""Tests of the offset-free z controller: observer design and bias removal."""

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are
from test_linear_mpc import StepRef, rk4_loop

from quadsyn.controllers import linear_mpc as lm
from quadsyn.controllers import offset_free_mpc as of
from quadsyn.controllers import synthesize_entry
from quadsyn.errors import RecipeError, SynthesisError
from quadsyn.models import rigid_body as rb

A = np.array([[1.0, 0.0], [0.2, 1.0]])          # z subsystem shape: (v_z, z) with v_z' = F/m
B = np.array([[0.025], [0.0025]])


def test_pole_placement_puts_the_error_poles_where_asked():
    Ab, Bb, Cb = of.augmented(A, B)
    L = of.observer_pole_placement(Ab, Cb, [0.5, 0.6, 0.7])
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(Ab + L @ Cb).real), [0.5, 0.6, 0.7],
                               atol=1e-9)


def test_kalman_gain_matches_the_dual_riccati_solution():
    Ab, Bb, Cb = of.augmented(A, B)
    q, qd, r = np.array([1e-3, 1e-3]), 1e-2, np.array([1e-3, 1e-3])
    L = of.observer_kalman(Ab, Bb, Cb, q, qd, r)
    W, V = np.diag([*q, qd]), np.diag(r)
    Pp = solve_discrete_are(Ab.T, Cb.T, W, V)              # a-priori covariance
    K = Pp @ Cb.T @ np.linalg.inv(Cb @ Pp @ Cb.T + V)
    np.testing.assert_allclose(L, -Ab @ K, rtol=1e-12, atol=0)


def iterated_kalman_gain(Ab, Bb, Cb, q_x, q_d, r_y, iterations=5000, tol=1e-13):
    """The gain a filterpy KalmanFilter settles to by predict/update, in the observer
    convention (the way quadsyn computed it before the DARE)."""
    from filterpy.kalman import KalmanFilter
    kf = KalmanFilter(dim_x=3, dim_z=2, dim_u=1)
    kf.F, kf.B, kf.H = Ab, Bb, Cb
    kf.Q, kf.R, kf.P = np.diag([*q_x, q_d]), np.diag(r_y), np.eye(3)
    prev = None
    for k in range(iterations):
        kf.predict(u=np.zeros(1))
        kf.update(np.zeros(2))
        if prev is not None and np.max(np.abs(kf.K - prev)) < tol:
            return -Ab @ kf.K, k
        prev = kf.K.copy()
    raise AssertionError("the iterated gain did not settle")


@pytest.mark.parametrize("noise", [([1e-3, 1e-3], 1e-2, [1e-3, 1e-3]),
                                   ([1e-4, 1e-4], 1e-1, [1e-4, 1e-4])])   # the defaults
def test_dare_gain_equals_the_gain_predict_update_settles_to(noise):
    Ab, Bb, Cb = of.augmented(A, B)
    L = of.observer_kalman(Ab, Bb, Cb, *noise)
    L_it, k = iterated_kalman_gain(Ab, Bb, Cb, *noise)
    diff = np.max(np.abs(L - L_it))
    print(f"DARE vs {k} predict/update iterations: max |L - L_iterated| = {diff:.3g} "
          f"(|L| max {np.max(np.abs(L)):.3g})")
    assert k > 10                                          # it really iterated
    np.testing.assert_allclose(L, L_it, rtol=1e-9, atol=1e-12)


def test_kalman_gain_without_a_detectable_disturbance_is_refused():
    Ab, Bb, Cb = of.augmented(A, np.zeros((2, 1)))       # d never reaches the outputs
    with pytest.raises(SynthesisError, match="observer: no steady-state Kalman gain"):
        of.observer_kalman(Ab, Bb, Cb, [1e-3, 1e-3], 1e-2, [1e-3, 1e-3])


@pytest.mark.parametrize("kind", ["pole_placement", "kalman"])
def test_observer_removes_a_known_bias_on_the_linear_model(kind):
    Ab, Bb, Cb = of.augmented(A, B)
    L = of.observer_pole_placement(Ab, Cb, [0.5, 0.6, 0.7]) if kind == "pole_placement" else \
        of.observer_kalman(Ab, Bb, Cb, [1e-4, 1e-4], 1e-1, [1e-4, 1e-4])
    d, x, zh = -3.0, np.array([0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    for k in range(80):
        u = np.sin(0.3 * k)
        y = x.copy()
        zh = Ab @ zh + Bb.ravel() * u + L @ (Cb @ zh - y)  # z_hat+ = A z_hat + B u + L(Cz_hat - y)
        x = A @ x + B.ravel() * (u + d)
    np.testing.assert_allclose(zh[2], d, atol=1e-8)


@pytest.fixture(scope="module")
def artifacts():
    return (synthesize_entry({"name": "lmpc", "type": "linear_mpc"}, "c0"),
            synthesize_entry({"name": "of", "type": "offset_free_mpc"}, "c1"))


def test_offset_free_z_settles_on_the_reference_with_a_thrust_bias(artifacts):
    plant = rb.RigidBodyPlant(rb.ME425, input_bias=[-0.1] * 4)
    x0 = np.r_[np.zeros(11), 1.0]
    X, U, D = rk4_loop(plant, of.build(artifacts[1]), StepRef([0, 0, 1, 0]), x0, 10.0)
    # the bias is -0.1 on every motor: d = 4 * (-0.1) * k_F in thrust units
    np.testing.assert_allclose(D[-1]["d_hat"], -0.4 * rb.ME425.k_F, rtol=1e-6)
    assert 1.0 - X[:, 11].min() < 0.5                      # the drop
    assert np.all(np.abs(X[25:, 11] - 1.0) < 0.01)          # compensated within 5 s
    # without the observer the same bias leaves a steady offset
    X2, _, _ = rk4_loop(plant, lm.build(artifacts[0]), StepRef([0, 0, 1, 0]), x0, 10.0)
    assert X2[-1, 11] - 1.0 < -0.05 and abs(X2[-1, 11] - X2[-5, 11]) < 1e-3


def test_observer_spec_is_checked():
    with pytest.raises(RecipeError, match=r"c\.observer\.poles should lie inside"):
        synthesize_entry({"name": "o", "type": "offset_free_mpc",
                          "observer": {"poles": [0.5, 0.6, 1.2]}}, "c")
    with pytest.raises(RecipeError, match=r"c\.observer\.poles should be distinct .* are "
                                          r"\[0\.5, 0\.5, 0\.7\]"):
        synthesize_entry({"name": "o", "type": "offset_free_mpc",
                          "observer": {"poles": [0.5, 0.5, 0.7]}}, "c")
    with pytest.raises(RecipeError, match=r"c\.observer\.enabled should be true or false"):
        synthesize_entry({"name": "o", "type": "offset_free_mpc",
                          "observer": {"enabled": "yes"}}, "c")
    with pytest.raises(RecipeError, match=r"c\.observer\.poles is a key of observer type "
                                          r"pole_placement, not of kalman"):
        synthesize_entry({"name": "o", "type": "offset_free_mpc",
                          "observer": {"type": "kalman", "poles": [0.5, 0.6, 0.7]}}, "c")
