"""Tests of the thrust-propelled translational model and its feedback-linearisation law."""

import casadi as ca
import numpy as np
import pytest

from quadsyn.models import translational as tm

G = tm.G


def test_hover_is_an_equilibrium():
    assert np.allclose(tm.f(np.zeros(6), [G, 0.0, 0.0]), 0.0)


def test_zyx_thrust_direction_matches_rotation_matrices():
    phi, theta, psi = 0.1, -0.2, 0.7
    Rx = np.array([[1, 0, 0], [0, np.cos(phi), -np.sin(phi)], [0, np.sin(phi), np.cos(phi)]])
    Ry = np.array([[np.cos(theta), 0, np.sin(theta)], [0, 1, 0],
                   [-np.sin(theta), 0, np.cos(theta)]])
    Rz = np.array([[np.cos(psi), -np.sin(psi), 0], [np.sin(psi), np.cos(psi), 0], [0, 0, 1]])
    assert np.allclose(tm.thrust_direction(phi, theta, psi), (Rz @ Ry @ Rx)[:, 2])


def test_casadi_form_matches_numpy():
    rng = np.random.default_rng(1)
    x, u = rng.standard_normal(6), np.array([11.0, 0.1, -0.15])
    xs, us = ca.SX.sym("x", 6), ca.SX.sym("u", 3)
    fun = ca.Function("f", [xs, us], [tm.f_casadi(xs, us, 0.4)])
    assert np.allclose(np.array(fun(x, u)).ravel(), tm.f(x, u, 0.4))


@pytest.mark.parametrize("psi", [0.0, 0.5, -2.0])
def test_feedback_linearisation_gives_the_commanded_acceleration(psi):
    rng = np.random.default_rng(2)
    v = rng.uniform(-1.5, 1.5, (50, 3))
    u = tm.u_b(v, psi)
    acc = tm.f(np.zeros((50, 6)), u, psi)[:, 3:]
    assert np.allclose(acc, v)
    vs = ca.SX.sym("v", 3)
    fun = ca.Function("ub", [vs], [tm.u_b(vs, psi, lib=ca)])
    assert np.allclose(np.array(fun(v[0])).ravel(), u[0])


def test_linearisation_matches_finite_differences():
    A, B = tm.linearisation(0.3)
    h = 1e-6
    u0 = np.array([G, 0.0, 0.0])
    Bfd = np.column_stack([(tm.f(np.zeros(6), u0 + h * e, 0.3)
                            - tm.f(np.zeros(6), u0 - h * e, 0.3)) / (2 * h)
                           for e in np.eye(3)])
    assert np.allclose(B, Bfd, atol=1e-6)
    assert np.allclose(A[:3, 3:], np.eye(3))


def test_plant_protocol():
    plant = tm.TranslationalPlant(T_limit=2 * G, eps_c_deg=10)
    assert plant.state_names == ("x", "y", "z", "vx", "vy", "vz")
    assert np.allclose(plant.u_max, [2 * G, np.radians(10), np.radians(10)])
    x0 = np.array([1, 2, 3, 0, 0, -1.0])
    assert plant.pose(np.vstack([x0, x0])).shape == (2, 4)
