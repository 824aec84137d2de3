import numpy as np
import pytest

from quadsyn.report.metrics import run_metrics, settling_time
from quadsyn.sim.result import SimResult


class _Plant:
    input_names = ("a", "b")
    u_min = np.array([-1.0, -1.0])
    u_max = np.array([1.0, 1.0])


def _result(err_x, t, U=None):
    n = t.shape[0]
    pose = np.zeros((n, 4))
    ref = np.zeros((n, 4))
    ref[:, 0] = err_x
    U = np.zeros((n, 2)) if U is None else U
    return SimResult(t=t, X=pose.copy(), U=U, ref=ref, ref_rate=np.zeros((n, 4)), pose=pose,
                     state_names=("x", "y", "z", "psi"), input_names=("a", "b"),
                     control_t=t, control_u=U, step_time_s=np.full(n, 1e-3),
                     diagnostics=[{"success": True}] * n)


def test_metrics_of_a_trace_with_known_errors():
    t = np.linspace(0.0, 10.0, 1001)
    e = 2.0 * np.exp(-t)                        # x error only
    m = run_metrics(_result(e, t), {}, _Plant(), steady_after_s=5.0)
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
    m = run_metrics(_result(np.zeros(11), t, U), {}, _Plant(), steady_after_s=0.5)
    assert m["constraint_violations"] == 2
    m = run_metrics(_result(np.zeros(11), t, U), {"u_max": [0.5, 0.5]}, _Plant(), 0.5)
    assert m["constraint_violations"] == 3       # the controller's tighter bound counts too


def test_settling_time_never():
    t = np.linspace(0, 1, 5)
    assert settling_time(t, np.array([1.0, 0.5, 0.01, 0.02, 0.5])) is None
    assert settling_time(t, np.zeros(5)) is None
