import numpy as np
import pytest

from quadsyn.evaluate.windows import control_period, segments, settling_time, window_metrics
from quadsyn.sim.result import SimResult


def _run(t, ref, pose, control_t=None):
    n = t.shape[0]
    control_t = t if control_t is None else control_t
    return SimResult(t=t, X=pose.copy(), U=np.zeros((n, 1)), ref=ref,
                     ref_rate=np.zeros((n, 4)), pose=pose, state_names=("x", "y", "z", "psi"),
                     input_names=("a",), control_t=control_t,
                     control_u=np.zeros((control_t.shape[0], 1)),
                     step_time_s=np.zeros(control_t.shape[0]))


def _steps_run():
    """Set point x = 0 on [0, 10), x = 2 on [10, 20]; the plant starts on it and follows the
    step as 2 (1 - exp(-(t - 10)))."""
    t = np.round(np.arange(0, 20.001, 0.01), 10)
    ref = np.zeros((t.size, 4))
    ref[t >= 10, 0] = 2.0
    pose = np.zeros((t.size, 4))
    late = t >= 10
    pose[late, 0] = 2.0 * (1 - np.exp(-(t[late] - 10)))
    return t, ref, pose


def test_steps_are_cut_at_each_set_point_change():
    t, ref, pose = _steps_run()
    assert segments(t, ref, np.zeros_like(ref)) == [0, 1000]
    w = window_metrics(_run(t, ref, pose), steady_after_s=20 / 3)
    s0, s1 = w["segments"]
    # the first segment starts on the reference: inside the 1 mm floor from the start
    assert s0["settling_time_s"] == 0.0 and s0["change"] == 0.0
    # the second: 2 exp(-tau) < 5 % of the 2 m change from tau = ln 20 = 2.9957 on
    assert s1["change"] == pytest.approx(2.0)
    assert s1["settling_time_s"] == pytest.approx(3.0)
    assert w["settling_time_s"] == pytest.approx(3.0)
    # steady windows: the last two thirds of each segment; the step at 10 s is not in them
    assert s1["steady_from_s"] == pytest.approx(10 + 10 / 3)
    tau0 = np.ceil((10 / 3) * 100 - 1e-6) / 100          # first grid point of the window
    assert w["steady_max_abs_error"]["x"] == pytest.approx(2 * np.exp(-tau0))
    assert w["transient_max_abs_error"]["x"] == pytest.approx(2.0)


def test_a_moving_reference_is_one_window_from_steady_after():
    t = np.linspace(0, 10, 1001)
    ref = np.zeros((t.size, 4))
    ref[:, 0] = np.sin(t)
    pose = ref.copy()
    pose[:, 0] -= 3 * np.exp(-t)                      # error 3 e^{-t}
    r = _run(t, ref, pose)
    r.ref_rate[:, 0] = np.cos(t)
    w = window_metrics(r, steady_after_s=4.0)
    assert w["kind"] == "single" and len(w["segments"]) == 1
    assert w["steady_max_abs_error"]["x"] == pytest.approx(3 * np.exp(-4.0))
    steady = t >= 4.0
    assert w["steady_rmse"]["x"] == pytest.approx(np.sqrt(np.mean(9 * np.exp(-2 * t[steady]))))
    assert w["settling_time_s"] == pytest.approx(3.0)  # 3 e^{-t} < 0.15 from ln 20 on


def test_settling_band_and_never():
    t = np.linspace(0, 1, 5)
    assert settling_time(t, np.array([1.0, 0.5, 0.01, 0.02, 0.5]), 1.0) is None
    assert settling_time(t, np.array([1.0, 0.5, 0.01, 0.02, 0.04]), 1.0) == pytest.approx(0.5)
    assert settling_time(t, np.full(5, 5e-4), 0.0) == 0.0    # the 1 mm floor


def test_control_period_requested_and_actual():
    t = np.linspace(0, 1, 101)
    ct = np.arange(30) / 30.0
    r = _run(t, np.zeros((101, 4)), np.zeros((101, 4)), control_t=ct)
    p = control_period(r, {"type": "kinematic", "period_s": 1 / 30})
    assert p["requested"] == pytest.approx(1 / 30) and p["actual"] == pytest.approx(1 / 30)
    shooting = {"type": "lyapunov_nmpc", "horizon_s": 1.0, "steps": 20}
    assert control_period(r, shooting)["requested"] == 0.05


def test_a_disturbance_from_rest_is_judged_on_position_not_yaw():
    """Starting on the set point, an input bias opens a 0.2 m offset in z: never settles (the
    1 mm floor), while a pure yaw turn from the set point is judged on the yaw error."""
    t = np.linspace(0, 10, 1001)
    ref = np.zeros((t.size, 4))
    pose = np.zeros((t.size, 4))
    pose[:, 2] = -0.2 * (1 - np.exp(-t))
    w = window_metrics(_run(t, ref, pose), steady_after_s=4.0)
    assert w["error"] == "position" and w["settling_time_s"] is None
    ref[:, 3] = 1.0
    pose[:, 2] = 0.0
    pose[:, 3] = 1.0 - np.exp(-t)                    # yaw error e^{-t} from 1 rad
    w = window_metrics(_run(t, ref, pose), steady_after_s=4.0)
    assert w["error"] == "yaw" and w["settling_time_s"] == pytest.approx(3.0)
