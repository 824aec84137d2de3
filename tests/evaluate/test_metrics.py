import numpy as np
import pytest

from quadsyn.controllers.base import Constraints, is_failure
from quadsyn.evaluate.metrics import (
    constraint_violations,
    diagnostics_summary,
    run_metrics,
    settling_time,
)
from quadsyn.sim.result import SimResult


class _Plant:
    input_names = ("a", "b")
    u_min = np.array([-1.0, -1.0])
    u_max = np.array([1.0, 1.0])


def _result(err_x, t, U=None, diagnostics=None):
    n = t.shape[0]
    pose = np.zeros((n, 4))
    ref = np.zeros((n, 4))
    ref[:, 0] = err_x
    U = np.zeros((n, 2)) if U is None else U
    return SimResult(t=t, X=pose.copy(), U=U, ref=ref, ref_rate=np.zeros((n, 4)), pose=pose,
                     state_names=("x", "y", "z", "psi"), input_names=("a", "b"),
                     control_t=t, control_u=U, step_time_s=np.full(n, 1e-3),
                     diagnostics=diagnostics or [{"status": "solved"}] * n)


def test_metrics_of_a_trace_with_known_errors():
    t = np.linspace(0.0, 10.0, 1001)
    e = 2.0 * np.exp(-t)                        # x error only
    m = run_metrics(_result(e, t), {"type": "kinematic", "period_s": 0.1}, _Plant(),
                    steady_after_s=5.0)
    # RMSE = sqrt(mean(4 e^{-2t})) on the grid
    assert m["rmse"]["x"] == pytest.approx(np.sqrt(np.mean(4 * np.exp(-2 * t))))
    assert m["rmse"]["y"] == 0.0
    assert m["max_abs_error"]["x"] == pytest.approx(2.0)
    assert m["steady_max_abs_error"]["x"] == pytest.approx(2.0 * np.exp(-5.0))
    # below 5 % of the initial error from t = ln 20 = 2.9957 on: the next grid point
    assert m["settling_time_s"] == pytest.approx(3.0)
    assert m["step_time_ms"]["median"] == pytest.approx(1.0)
    assert m["constraint_violations"] == 0 and m["solver_failures"] == 0


def test_constraint_violations_counted_per_step():
    t = np.linspace(0, 1, 11)
    U = np.zeros((11, 2))
    U[3, 0] = 1.0 + 2e-6                          # over by more than 1e-6
    U[5, 1] = -1.0 - 5e-7                         # within tolerance
    U[7] = [2.0, -2.0]                            # both inputs, one step
    U[4, 1] = 0.7                                 # inside the plant's bound only
    res = _result(np.zeros(11), t, U)
    assert constraint_violations(res, Constraints(), _Plant()) == 2
    tighter = Constraints(u_max=np.array([0.5, 0.5]))
    assert constraint_violations(res, tighter, _Plant()) == 3   # the controller's bound counts too
    rate = Constraints(du_max=np.array([1.0, 0.8]))
    # changes U[k] - U[k-1]: a by +-(1 + 2e-6) at steps 3, 4 and +-2 at 7, 8 (> 1.0); b by 0.7
    # at step 4 (< 0.8), by -1.7 - 5e-7 at 5 and 1 + 5e-7 at 6 (> 0.8): steps 3-8 are six
    assert constraint_violations(res, rate, _Plant()) == 6


def test_state_bounds_of_the_stated_constraints_are_counted_at_control_instants():
    t = np.linspace(0, 1, 11)
    res = _result(np.zeros(11), t)
    res.X[:, 2] = np.linspace(0.0, 1.0, 11)       # z = 0, 0.1, ..., 1.0
    # z > 0.45 at t = 0.5 ... 1.0: six steps; a bound on a state the plant has not is ignored
    c = Constraints(state_bounds={"z": (-1.0, 0.45), "alpha": (-0.1, 0.1)})
    assert constraint_violations(res, c, _Plant()) == 6


def test_run_metrics_reads_the_constraints_the_family_states():
    # lyapunov_nmpc states its du_max and state_bounds: a jump of 0.6 > du_max 0.5 at step 5
    t = np.linspace(0, 1, 11)
    U = np.zeros((11, 2))
    U[5:, 0] = 0.6
    art = {"type": "lyapunov_nmpc", "period_s": 0.1, "u_min": None, "u_max": None,
           "du_max": [0.5, 0.5],
           "state_bounds": {"x": [-1.0, 1.0]}}
    assert run_metrics(_result(np.zeros(11), t, U), art, _Plant(), 0.5)[
        "constraint_violations"] == 1


def test_solver_failures_count_failed_statuses():
    t = np.linspace(0, 1, 5)
    diags = [{"status": s, "fallback": s == "failed", "iterations": i}
             for i, s in enumerate(("solved", "failed", "relaxed", "over_budget", "solved"))]
    art = {"type": "kinematic", "period_s": 0.1}
    m = run_metrics(_result(np.zeros(5), t, diagnostics=diags), art, _Plant(), 0.5)
    assert m["solver_failures"] == 2                  # failed and relaxed
    assert is_failure("failed") and not is_failure("over_budget") and not is_failure(None)
    d = m["diagnostics"]
    assert d["status_solved_steps"] == 2 and d["status_relaxed_steps"] == 1
    assert d["fallback_steps"] == 1 and d["iterations_mean"] == 2.0 and d["iterations_max"] == 4
    assert diagnostics_summary([]) == {"control_steps": 0}


def test_settling_time_never():
    t = np.linspace(0, 1, 5)
    assert settling_time(t, np.array([1.0, 0.5, 0.01, 0.02, 0.5])) is None
    assert settling_time(t, np.zeros(5)) == 0.0     # on the reference from the start: settled


def test_chattering_counts_reversals_and_travel_per_second():
    from quadsyn.evaluate.metrics import chattering
    t = np.arange(5) * 0.5                                  # a 2 s run
    U = np.column_stack([[0, 1, 0, 1, 0],                   # du = +1 -1 +1 -1: 3 reversals
                         [0, 0.1, 0.2, 0.3, 0.4],           # a ramp: none, travel 0.4
                         [0, 1e-9, 0, 1e-9, 0]])            # noise below tol: not counted
    c = chattering(t, U, ["a", "b", "c"])
    assert c["sign_changes_per_s"] == {"a": 1.5, "b": 0.0, "c": 0.0}
    assert c["total_variation_per_s"]["a"] == pytest.approx(2.0)
    assert c["total_variation_per_s"]["b"] == pytest.approx(0.2)
    assert chattering(t[:2], U[:2], ["a", "b", "c"])["sign_changes_per_s"]["a"] == 0.0


def test_extrapolation_names_the_axes_whose_commands_leave_the_identified_range():
    from quadsyn.evaluate.metrics import extrapolation
    exc = {"u_l": {"command": [-0.6, 0.6]}, "u_m": {"command": [-1.0, 1.0]}}
    U = np.array([[0.0, 0.5, 9.0], [0.65, -1.05, 9.0], [0.3, 0.0, 9.0]])
    names = ("u_l_ref", "u_m_ref", "u_n_ref")
    # 0.65 is inside 0.6 + 10 % of 0.6; -1.05 inside -1 - 0.1; u_n has no range: not judged
    assert extrapolation(U, names, exc) == {}
    U[1, 0] = 0.67
    assert extrapolation(U, names, exc) == {"u_l": {"flown": [0.0, 0.67],
                                                    "identified": [-0.6, 0.6]}}
    assert extrapolation(U, names, None) == {}
