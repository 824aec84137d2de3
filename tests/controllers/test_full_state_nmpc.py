"""Tests of the full-state NMPC on the nonlinear rigid-body model."""

import numpy as np
import pytest
from test_linear_mpc import StepRef, rk4_loop

from quadsyn.controllers import full_state_nmpc as fn
from quadsyn.controllers import linear_mpc as lm
from quadsyn.controllers import synthesize_entry
from quadsyn.errors import RecipeError
from quadsyn.models import rigid_body as rb


def test_rk4_map_keeps_hover_and_matches_a_fine_integration():
    af = rb.ME425
    xs, us = rb.trim(af)
    F = fn.rk4_map(af, 0.2, 2)
    np.testing.assert_allclose(np.array(F(xs, us)).ravel(), xs, atol=1e-12)
    x0 = np.r_[0.1, -0.1, 0.05, 0.02, -0.03, 0.4, 0.5, -0.2, 0.1, 1, 2, 3]
    u = us + np.array([0.05, -0.02, 0.01, 0.0])
    x = x0.copy()
    for _ in range(200):                                   # reference: 200 RK4 steps of 1 ms
        k1 = rb.f(x, u, af)
        k2 = rb.f(x + 5e-4 * k1, u, af)
        k3 = rb.f(x + 5e-4 * k2, u, af)
        k4 = rb.f(x + 1e-3 * k3, u, af)
        x = x + 1e-3 / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(np.array(F(x0, u)).ravel(), x, atol=1e-5)


def test_nmpc_reaches_a_set_point_faster_than_the_linear_mpc():
    art = synthesize_entry({"name": "n", "type": "full_state_nmpc", "N": 15}, "c")
    assert art["certificate"]["passed"] and art["level"] == "motor"
    plant = rb.RigidBodyPlant(rb.ME425)
    ref = StepRef([2, 0, 1, 0])
    settle = {}
    for name, ctrl in (("nmpc", fn.build(art)),
                       ("lmpc", lm.build(synthesize_entry({"name": "l", "type": "linear_mpc"},
                                                       "c")))):
        X, U, D = rk4_loop(plant, ctrl, ref, np.zeros(12), 8.0)
        err = np.linalg.norm(X[:, 9:12] - [2, 0, 1], axis=1)
        settle[name] = 0.2 * (np.where(err > 0.05 * np.sqrt(5))[0][-1] + 1)
        assert U.min() >= rb.ME425.u_min and U.max() <= rb.ME425.u_max
        assert all(d["status"] == "solved" and not d["fallback"] for d in D)
    assert settle["nmpc"] < settle["lmpc"] < 8.0


def test_nmpc_keys_are_checked():
    with pytest.raises(RecipeError, match=r"c\.solver should be one of ipopt"):
        synthesize_entry({"name": "n", "type": "full_state_nmpc", "solver": "snopt"}, "c")
