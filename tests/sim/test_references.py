import numpy as np
import pytest
from helpers import M100, ROOT, needs_m100

from quadsyn.errors import RecipeError
from quadsyn.sim.references import FigureEight, make_reference

T_CHECK = np.linspace(0.5, 9.5, 7)


def _fd_check(ref, t=T_CHECK, h=1e-5):
    p, dp, ddp = ref.eval(t)
    pp, dpp, _ = ref.eval(t + h)
    pm, dpm, _ = ref.eval(t - h)
    np.testing.assert_allclose(dp, (pp - pm) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(ddp, (dpp - dpm) / (2 * h), atol=1e-5)


def test_lissajous_table2_values_and_derivatives():
    ref = make_reference({"type": "lissajous", "x": [3, 0.4, 3], "y": [3, 0.8, 0],
                          "z": [1.5, 0.2, 8], "psi": 0}, "r")
    p, dp, _ = ref.eval(0.0)
    np.testing.assert_allclose(p, [3, 0, 8, 0])
    np.testing.assert_allclose(dp, [1.2, 2.4, 0.3, 0])       # A w at t = 0
    _fd_check(ref)


def test_figure_eight_derivatives():
    _fd_check(FigureEight(2.0, 0.5, [0, 0, 1], 0.0))


def test_csv_reference_is_a_c2_spline(tmp_path):
    t = np.linspace(0, 10, 101)
    import pandas as pd
    pd.DataFrame({"t": t, "x": np.sin(t), "y": t ** 2 / 10, "z": 1 + 0 * t,
                  "psi": 0.1 * t}).to_csv(tmp_path / "r.csv", index=False)
    ref = make_reference({"type": "csv", "path": "r.csv"}, "r", tmp_path)
    p, dp, ddp = ref.eval(np.array([5.0]))
    np.testing.assert_allclose(p[0], [np.sin(5), 2.5, 1, 0.5], atol=1e-4)
    np.testing.assert_allclose(dp[0, :2], [np.cos(5), 1.0], atol=1e-3)
    _fd_check(ref)


def test_steps_hold_and_zero_derivatives():
    ref = make_reference({"type": "steps", "times": [0, 5], "positions": [[0, 0, 1], [1, 2, 3]],
                          "yaws": [0, 0.5]}, "r")
    p, dp, _ = ref.eval(np.array([4.99, 5.0, 7.0]))
    np.testing.assert_allclose(p, [[0, 0, 1, 0], [1, 2, 3, 0.5], [1, 2, 3, 0.5]])
    assert not dp.any()


@pytest.mark.parametrize("spec,message", [
    ({"type": "spiral"}, r"r.type should be one of"),
    ({"type": "setpoint"}, r"r: missing required key 'position'"),
    ({"type": "steps", "times": [0, 0], "positions": [[0, 0, 0], [1, 1, 1]]},
     r"r.times should be a non-empty increasing list"),
    ({"type": "lissajous", "x": [1, 2], "y": 0, "z": 0},
     r"r.x has shape \(2,\) but should be \(3,\)"),
])
def test_bad_references(spec, message):
    with pytest.raises(RecipeError, match=message):
        make_reference(spec, "r")


@needs_m100
def test_log_reference_replays_the_desired_trajectory_and_scores_the_flight():
    import scipy.io as sio

    from quadsyn.recipe import load_recipe
    from quadsyn.stages.fly import flown_metrics
    recipe = load_recipe(ROOT / "recipes" / "m100_replay.yaml")
    scen = recipe.validate.scenarios[0]
    raw = sio.loadmat(M100 / "T_MinNorma_UAV_DinInv_Real_exp1.mat")
    hd, h = raw["hd"], raw["h"][:, :1801]
    p, dp, _ = scen.reference.make().eval(np.array([0.0, 10.0]))
    np.testing.assert_allclose(p[0], hd[:, 0], atol=1e-9)
    # time: nominal: the desired trajectory on the grid it was generated on, t_k = k / 30,
    # its rate the logged desired velocity hd_p
    t_log = raw["t"].ravel()
    assert t_log[300] == pytest.approx(10.0)
    np.testing.assert_allclose(p[1], hd[:, 300], atol=1e-6)
    np.testing.assert_allclose(dp[1, :3], raw["hd_p"][:3, 300], atol=1e-6)
    # from_log: the flight's first pose
    np.testing.assert_allclose(scen.initial.eta, h[:, 0], atol=1e-12)
    # compare: flown, second method: the raw errors on the log's own samples in the window
    m = flown_metrics(scen, 0.01)
    e = hd - h
    keep = (t_log >= scen.steady_after_s) & (t_log <= scen.duration_s)
    for j, a in enumerate("xyz"):
        assert m["steady_rmse"][a] == pytest.approx(np.sqrt(np.mean(e[j, keep] ** 2)), rel=0.03)


def test_log_reference_from_a_csv_flight(tmp_path):
    from quadsyn.scenario import Scenario, ValidateContext
    t = np.arange(0, 10, 0.05)
    d = {"t": t, "x": np.sin(t) + 0.1, "y": 0 * t, "z": 1 + 0 * t, "psi": 0 * t,
         "vx": np.cos(t), "vy": 0 * t, "vz": 0 * t, "psi_rate": 0 * t,
         "u_l_ref": 0 * t, "u_m_ref": 0 * t, "u_n_ref": 0 * t, "omega_ref": 0 * t,
         "xd": np.sin(t), "y_d": 0 * t, "z_d": 1 + 0 * t, "psi_d": 0 * t}
    import pandas as pd
    pd.DataFrame(d).to_csv(tmp_path / "f.csv", index=False)
    s = Scenario.parse({"name": "r", "duration_s": 9, "controllers": ["k"], "initial": "from_log",
                        "compare": "flown", "reference": {"type": "log", "path": "f.csv",
                                                          "columns": {"x_d": "xd"}}},
                       "s", ValidateContext(tmp_path, {"k": "velocity"}))
    np.testing.assert_allclose(s.initial.eta, [0.1, 0, 1, 0])
    np.testing.assert_allclose(s.initial.mu[0], 1.0)
    p, dp, _ = s.reference.make().eval(np.array([2.0]))
    assert p[0, 0] == pytest.approx(np.sin(2.0), abs=1e-4)
    assert dp[0, 0] == pytest.approx(np.cos(2.0), abs=1e-3)
    e = s.reference.flown_error(np.array([1.0, 3.0]))
    np.testing.assert_allclose(e[:, 0], -0.1, atol=1e-12)      # desired - flown
