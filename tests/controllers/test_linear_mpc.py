"""Tests of the motor-level linear MPC: synthesis, steady-state target, QP, closed loop."""

import numpy as np
import pytest
import yaml

from quadsyn.controllers import linear_mpc as lm
from quadsyn.controllers import synthesize_entry
from quadsyn.controllers.base import REGISTRY
from quadsyn.controllers.motor_design import input_bounds, motor_margin
from quadsyn.controllers.qp_solvers import ConicQP, DaqpQP
from quadsyn.errors import QuadsynError, RecipeError, SynthesisError
from quadsyn.models import rigid_body as rb
from quadsyn.sim.plants import initial_state
from quadsyn.sim.references import Steps


def StepRef(p):
    """A constant pose (x, y, z, yaw) as the simulator's references give it."""
    return Steps([0.0], [list(p)])


def rk4_loop(plant, ctrl, ref, x0, duration, dt=0.01):
    """A small local closed loop: RK4 with zero-order hold at ctrl.period."""
    every = int(round(ctrl.period / dt))
    x, X, U, D = np.array(x0, float), [], [], []
    ctrl.reset()
    for k in range(int(round(duration / dt))):
        if k % every == 0:
            u = ctrl(k * dt, x, ref)
            U.append(u)
            X.append(x.copy())
            D.append(dict(ctrl.diagnostics))
        k1 = plant.f(x, u)
        k2 = plant.f(x + dt / 2 * k1, u)
        k3 = plant.f(x + dt / 2 * k2, u)
        k4 = plant.f(x + dt * k3, u)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    X.append(x.copy())
    return np.array(X), np.array(U), D


@pytest.fixture(scope="module")
def artifact():
    return synthesize_entry({"name": "lmpc", "type": "linear_mpc"}, "synthesize.controllers[0]")


def test_artifact_is_plain_yaml_with_certified_terminal_sets(artifact):
    text = yaml.safe_dump(artifact)
    assert "numpy" not in text
    assert artifact["level"] == "motor" and REGISTRY["linear_mpc"].level == "motor"
    assert artifact["certificate"]["passed"]
    for s in ("x", "y", "z", "yaw"):
        sub = artifact["subsystems"][s]
        ts = sub["terminal_set"]
        assert ts["n_rows"] == len(ts["b"]) and ts["vertex_count"] >= 2 * len(sub["states"])
        assert artifact["certificate"][s]["invariance_sampling"]["violations"] == 0
        assert artifact["certificate"][s]["invariance_lp"]["margin"] >= -1e-9
        assert sub["closed_loop_spectral_radius"] < 1


def test_input_bounds_keep_every_motor_inside_its_limits():
    af = rb.ME425
    lo, hi = input_bounds(af, {"F": 0.5, "M_alpha": 0.3, "M_beta": 0.3, "M_gamma": 0.2}, "k")
    # closed form for the plus layout: F moves each motor by F/(4 k_F), M_b motors 1, 3 by
    # M_b/(2 k_F L), M_g each motor by M_g/(4 k_M); headroom 1.5 - u_s up and u_s down
    us = af.mass * af.g / (4 * af.k_F)
    np.testing.assert_allclose(hi, [0.5 * (1.5 - us) * 4 * 28, 0.3 * us * 2 * 5.6,
                                    0.3 * us * 2 * 5.6, 0.2 * us * 4 * 11])
    np.testing.assert_allclose(lo[0], -0.5 * us * 4 * 28)
    assert motor_margin(af, lo, hi) >= -1e-12
    with pytest.raises(RecipeError, match="motor 1 take 1.2 of its headroom"):
        input_bounds(af, {"F": 0.7, "M_alpha": 0.3, "M_beta": 0.3, "M_gamma": 0.2}, "k")


def test_steady_state_target_solves_the_target_equations(artifact):
    for sub in artifact["subsystems"].values():
        mpc = lm.SubsystemMPC(sub, 5)
        A, B, C = (np.asarray(sub[k]) for k in ("A", "B", "C"))
        for r, d in ((0.7, 0.0), (-1.3, 0.05 * sub["input_bounds"][1])):
            xs, us, ok = mpc.target(r, d)
            assert ok
            # [[I - A, -B], [C, 0]] [x_s; u_s] = [B d; r]
            np.testing.assert_allclose((np.eye(len(xs)) - A) @ xs - B.ravel() * us,
                                       B.ravel() * d, atol=1e-12)
            np.testing.assert_allclose(C @ xs, [r], atol=1e-12)
        # closed form: the integrator chains sit still at the reference with u_s = -d
        xs, us, _ = mpc.target(0.7, 0.0)
        np.testing.assert_allclose(xs, np.eye(len(xs))[-1] * 0.7, atol=1e-12)
        xs, us, _ = mpc.target(0.7, 0.1 * sub["input_bounds"][1])
        np.testing.assert_allclose(us, -0.1 * sub["input_bounds"][1], rtol=1e-12)


def test_unreachable_reference_gets_the_least_violation_target():
    art = synthesize_entry({"name": "l", "type": "linear_mpc", "output_limits": {"z": [-1, 1.5]}},
                        "c")
    mpc = lm.SubsystemMPC(art["subsystems"]["z"], 10)
    xs, us, ok = mpc.target(3.0)
    assert not ok and xs[1] == pytest.approx(1.5) and us == pytest.approx(0.0)
    lo, hi = art["subsystems"]["z"]["input_bounds"]
    xs, us, ok = mpc.target(0.5, d=-2 * hi)        # no input can cancel this disturbance
    assert not ok and us == pytest.approx(hi)


def test_condensed_prediction_matches_the_recursion():
    rng = np.random.default_rng(4)
    A, B = rng.normal(size=(3, 3)) * 0.5, rng.normal(size=(3, 1))
    Phi, Gam = lm.condensed(A, B, 6)
    x0, U = rng.normal(size=3), rng.normal(size=6)
    x, pred = x0, []
    for u in U:
        x = A @ x + B.ravel() * u
        pred.append(x)
    np.testing.assert_allclose(Phi @ x0 + Gam @ U, np.concatenate(pred), atol=1e-12)


def test_mpc_equals_lqr_where_no_constraint_is_active(artifact):
    # with the LQR Riccati P as terminal cost the unconstrained MPC is the LQR law
    for sub in artifact["subsystems"].values():
        mpc = lm.SubsystemMPC(sub, 20)
        x = 0.01 * np.ones(len(sub["states"]))
        u, info = mpc.solve(x, 0.0)
        assert info["status"] == "solved"
        np.testing.assert_allclose(u, (np.asarray(sub["K"]) @ x)[0], rtol=1e-6, atol=1e-9)


def test_regulation_from_2m_and_45deg_within_8s_with_limits_held(artifact):
    plant = rb.RigidBodyPlant(rb.ME425)
    ctrl = lm.build(artifact)
    x0 = initial_state("rigid_body", {"position": [2, 2, 2], "yaw_deg": 45}, "initial")
    X, U, D = rk4_loop(plant, ctrl, StepRef([0, 0, 0, 0]), x0, 10.0)
    t = np.arange(len(X)) * ctrl.period
    late = t >= 8.0
    assert np.all(np.abs(X[late][:, 9:12]) < 0.1) and np.all(np.abs(X[late][:, 5]) < 0.04)
    assert np.abs(X[:, 3:5]).max() <= np.deg2rad(2.0)
    assert U.min() >= rb.ME425.u_min and U.max() <= rb.ME425.u_max
    assert all(d["status"] == "solved" and not d["fallback"] for d in D)


def test_tracking_to_minus_2m_and_45deg_within_8s(artifact):
    plant = rb.RigidBodyPlant(rb.ME425)
    X, U, D = rk4_loop(plant, lm.build(artifact), StepRef([-2, -2, -2, np.pi / 4]),
                       np.zeros(12), 10.0)
    late = X[40:]                                  # from 8 s on (Ts = 0.2)
    assert np.all(np.abs(late[:, 9:12] + 2) < 0.1)
    assert np.all(np.abs(late[:, 5] - np.pi / 4) < 0.04)
    assert np.abs(X[:, 3:5]).max() <= np.deg2rad(2.0)


def test_constraints_that_leave_no_invariant_set_are_refused():
    spec = {"name": "bad", "type": "linear_mpc", "output_limits": {"z": [0.5, 2.0]}}
    with pytest.raises(RecipeError, match=r"synthesize\.controllers\[1\]\.output_limits\.z = "
                                             r"\[0\.5, 2\] leaves no invariant terminal set.*"
                                             r"hover at z = 0"):
        synthesize_entry(spec, "synthesize.controllers[1]")
    assert issubclass(SynthesisError, QuadsynError)      # the CLI maps it to exit code 2
    with pytest.raises(SynthesisError, match=r"c\.max_iterations = 2: for the terminal set of "
                                             r"subsystem x, .*did not converge in 2 iterations.*"
                                             r"the closed loop is stable"):
        synthesize_entry({"name": "b", "type": "linear_mpc", "max_iterations": 2}, "c")
    # hover exactly at the motor limit leaves no input headroom, hence no invariant set
    us = rb.trim(rb.ME425)[1][0]
    with pytest.raises(SynthesisError, match=r"c\.airframe: airframe me425\+custom: hover needs "
                                             r"u = 0\.700714.* at the limit"):
        synthesize_entry({"name": "b", "type": "linear_mpc",
                          "airframe": {"base": "me425", "u_max": float(us)}}, "c")
    # limits that contain hover are fine, and tighten the terminal set
    art = synthesize_entry({"name": "ok", "type": "linear_mpc",
                            "output_limits": {"z": [-0.5, 2.0]}}, "c")
    assert art["certificate"]["passed"]
    assert all(c["passed"] for c in art["certificate"]["checks"].values())


def test_recipe_values_are_checked():
    with pytest.raises(RecipeError, match="unknown key 'horizon'"):
        synthesize_entry({"name": "l", "type": "linear_mpc", "horizon": 3}, "c")
    with pytest.raises(RecipeError, match=r"c\.Q\.x has shape \(3,\) but should be \(4,\)"):
        synthesize_entry({"name": "l", "type": "linear_mpc", "Q": {"x": [1, 1, 1]}}, "c")
    with pytest.raises(RecipeError, match="c.solver should be one of"):
        synthesize_entry({"name": "l", "type": "linear_mpc", "solver": "gurobi"}, "c")


def test_start_outside_the_feasible_set_relaxes_the_terminal_constraint_only(artifact):
    """Too far for N = 3 steps to reach the terminal set: the QP is solved again without the
    terminal constraint, and the plan still keeps the pitch limit and the input bounds."""
    sub = artifact["subsystems"]["x"]
    mpc = lm.SubsystemMPC(sub, 3, artifact["solver"])
    x0 = np.array([0.0, 0.0, 0.0, 5.0])                  # (w_beta, beta, v_x, x): 5 m away
    u, info = mpc.solve(x0, 0.0)
    assert info["terminal_relaxed"] and not info["lqr_fallback"] and info["status"] == "relaxed"
    assert not info["fallback"]
    lo, hi = sub["input_bounds"]
    assert lo <= u <= hi
    U = mpc._U * mpc.scale
    A, B = np.asarray(sub["A"]), np.asarray(sub["B"])
    x, lim = x0.copy(), np.deg2rad(artifact["angle_limit_deg"] - artifact["angle_tightening_deg"])
    for k in range(2):                                   # state constraints at k = 1..N-1
        x = A @ x + B.ravel() * U[k]
        assert abs(x[1]) <= lim + 1e-9
    # from inside the feasible set the full QP solves as before
    u, info = mpc.solve(np.array([0.0, 0.0, 0.0, 0.05]), 0.0)
    assert info["status"] == "solved" and not info["terminal_relaxed"]


def test_daqp_own_api_gives_the_conic_answers_along_a_closed_loop(artifact):
    """DAQP through its own Python API and through CasADi's conic interface, fed the same
    states of a closed-loop run: the plans agree within 3e-5 (scaled input) at every step;
    so do they for N = 3 from 5 m away, where both relax the terminal constraint."""
    plant = rb.RigidBodyPlant(rb.ME425)
    x0 = initial_state("rigid_body", {"position": [2, 2, 2], "yaw_deg": 45}, "initial")
    X, _, _ = rk4_loop(plant, lm.build(artifact), StepRef([0, 0, 0, 0]), x0, 6.0)
    cases = [(s, int(artifact["N"]), [x[list(rb.SUBSYSTEMS[s][0])] for x in X])
             for s in ("x", "y", "z", "yaw")]
    cases.append(("x", 3, [np.array([0.0, 0.0, 0.0, 5.0]), np.array([0.0, 0.0, 0.0, 0.05])]))
    relaxed = []
    for s, N, states in cases:
        sub = artifact["subsystems"][s]
        own, conic = lm.SubsystemMPC(sub, N), lm.SubsystemMPC(sub, N, via_casadi=True)
        assert isinstance(own.qp, DaqpQP) and isinstance(conic.qp, ConicQP)
        for xs in states:
            u1, i1 = own.solve(xs, 0.0)
            u2, i2 = conic.solve(xs, 0.0)
            assert (i1["status"], i1["terminal_relaxed"]) == (i2["status"],
                                                              i2["terminal_relaxed"])
            relaxed.append(i1["terminal_relaxed"])
            np.testing.assert_allclose(own._U, conic._U, rtol=0, atol=3e-5)
            assert u1 == pytest.approx(u2, abs=3e-5 * own.scale)
    assert relaxed.count(True) == 1 and len(relaxed) == 4 * len(X) + 2
