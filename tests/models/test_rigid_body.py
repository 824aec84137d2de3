"""Tests of the rigid-body quadcopter: trim, Jacobians, decoupling, ZOH, plant."""

import casadi as ca
import numpy as np
import pytest

from quadsyn.errors import RecipeError, SynthesisError
from quadsyn.models import rigid_body as rb


@pytest.mark.parametrize("af", [rb.ME425, rb.CRAZYFLIE2])
def test_trim_is_an_equilibrium_with_equal_motors(af):
    xs, us = rb.trim(af, position=(1.0, -2.0, 3.0), yaw=0.4)
    np.testing.assert_allclose(us, af.mass * af.g / (4 * af.k_F) * np.ones(4), rtol=1e-12)
    assert np.max(np.abs(rb.f(xs, us, af))) < 1e-12


def test_input_matrix_matches_the_course_model():
    # Quad.m of the ME-425 project: K = [28 x4; 0 5.6 0 -5.6; -5.6 0 5.6 0; 11 -11 11 -11]
    K = np.array([[28, 28, 28, 28], [0, 5.6, 0, -5.6], [-5.6, 0, 5.6, 0], [11, -11, 11, -11]])
    np.testing.assert_allclose(rb.input_matrix(rb.ME425), K, atol=1e-12)


@pytest.mark.parametrize("af", [rb.ME425, rb.CRAZYFLIE2])
def test_casadi_and_numpy_forms_agree_and_jacobian_matches_differences(af):
    rng = np.random.default_rng(3)
    x = rng.normal(size=12) * 0.3
    u = af.u_max * rng.uniform(0.2, 0.8, size=4)
    X, U = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    fc = ca.Function("fc", [X, U], [rb.f_casadi(X, U, af)])
    np.testing.assert_allclose(np.array(fc(x, u)).ravel(), rb.f(x, u, af), rtol=1e-12, atol=1e-12)
    A, B = rb.linearize(af, x, u)
    h = 1e-6
    A_fd = np.column_stack([(rb.f(x + h * e, u, af) - rb.f(x - h * e, u, af)) / (2 * h)
                            for e in np.eye(12)])
    B_fd = np.column_stack([(rb.f(x, u + h * e, af) - rb.f(x, u - h * e, af)) / (2 * h)
                            for e in np.eye(4)])
    np.testing.assert_allclose(A, A_fd, rtol=1e-5, atol=1e-6 * np.abs(A).max())
    np.testing.assert_allclose(B, B_fd, rtol=1e-5, atol=1e-6 * np.abs(B).max())


@pytest.mark.parametrize("af", [rb.ME425, rb.CRAZYFLIE2])
def test_decoupling_pattern_holds_for_any_steady_state_target(af):
    rng = np.random.default_rng(0)
    T = rb.input_matrix(af)
    for _ in range(5):
        pos, yaw = rng.uniform(-5, 5, size=3), rng.uniform(-np.pi, np.pi)
        xs, us = rb.trim(af, pos, yaw)
        A, B = rb.linearize(af, xs, us)
        Bbar = B @ np.linalg.inv(T)
        # B_bar pattern: F only drives v_z, M_a only w_a, M_b only w_b, M_g only w_g
        pattern = np.zeros((12, 4), bool)
        pattern[8, 0] = pattern[0, 1] = pattern[1, 2] = pattern[2, 3] = True
        assert np.all(np.abs(Bbar[~pattern]) < 1e-9 * np.abs(Bbar).max())
        np.testing.assert_allclose([Bbar[8, 0], Bbar[0, 1], Bbar[1, 2], Bbar[2, 3]],
                                   [1 / af.mass, *(1 / np.asarray(af.inertia))], rtol=1e-9)
        # A: the full split holds in the heading frame, i.e. at yaw 0 for any position
        A0, B0 = rb.linearize(af, rb.hover_state(pos, 0.0), us)
        assert rb.coupling(A0, B0, T) < 1e-9 * np.abs(B0).max()
        sub = rb.decompose(A0, B0, T)
        np.testing.assert_allclose(sub["x"][0][2, 1], af.g)     # v_x' = g beta
        np.testing.assert_allclose(sub["y"][0][2, 1], -af.g)    # v_y' = -g alpha


def test_heading_frame_removes_the_yaw_coupling():
    af = rb.ME425
    yaw = 0.9
    xs, us = rb.trim(af, (0, 0, 0), yaw)
    A, B = rb.linearize(af, xs, us)
    # change of coordinates z = S x with S rotating velocity and position by Rz(-yaw)
    S = np.eye(12)
    c, s = np.cos(yaw), np.sin(yaw)
    for i in (6, 9):
        S[i:i + 2, i:i + 2] = [[c, s], [-s, c]]
    Ah, Bh = S @ A @ np.linalg.inv(S), S @ B
    assert rb.coupling(Ah, Bh, rb.input_matrix(af)) < 1e-9
    xh = rb.heading_frame(np.r_[np.zeros(5), yaw, c, s, 0, 2 * c, 2 * s, 0])
    np.testing.assert_allclose(xh[[6, 7, 9, 10]], [1, 0, 2, 0], atol=1e-15)


def test_zoh_of_a_double_integrator_has_the_closed_form():
    A = np.array([[0.0, 0.0], [1.0, 0.0]])
    B = np.array([[1.0], [0.0]])
    C = np.array([[0.0, 1.0]])
    Ad, Bd, _ = rb.discretize(A, B, C, 0.2)
    np.testing.assert_allclose(Ad, [[1, 0], [0.2, 1]], atol=1e-14)
    np.testing.assert_allclose(Bd.ravel(), [0.2, 0.02], atol=1e-14)   # (Ts, Ts^2/2)


def test_trim_outside_motor_limits_is_refused():
    heavy = rb.airframe_from_spec({"base": "me425", "mass": 30.0}, "airframe")
    with pytest.raises(SynthesisError, match="hover needs u = 2.6.* outside"):
        rb.trim(heavy)


def test_airframe_and_plant_specs_are_strict():
    with pytest.raises(RecipeError, match="airframe should be one of"):
        rb.airframe_from_spec("falcon", "airframe")
    with pytest.raises(RecipeError, match="unknown key 'wingspan'"):
        rb.airframe_from_spec({"wingspan": 1}, "airframe")


def test_plant_initial_state_pose_and_bias():
    plant = rb.RigidBodyPlant(rb.ME425, input_bias=[-0.1] * 4)
    x0 = rb.hover_state((2, 0, 1), np.pi / 4)
    np.testing.assert_allclose(plant.pose(x0[None]), [[2, 0, 1, np.pi / 4]])
    # the bias removes 4 * 0.1 * k_F of thrust: v_z' = -0.4 * 28 / 8
    np.testing.assert_allclose(plant.f(x0, plant.u_hover)[8], -0.4 * 28 / 8, rtol=1e-12)
