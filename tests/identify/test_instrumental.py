"""estimator: instrumental on closed-loop logs (simulated with known parameters, and the M100)."""

import warnings

import numpy as np
import pytest
import yaml
from helpers import M100, ROOT, needs_m100, run_cli

from quadsyn.errors import LogError
from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.identify.instrumental import first_stage, laguerre
from quadsyn.logs.flightlog import DataWarning, make_flight_log
from quadsyn.models.velocity import C_INDEX
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS, closed_loop_flight, closed_loop_log

C_IDX = C_INDEX                # p9, p11, p13, p18: the damping-like (inverse gain) parameters


@pytest.fixture(scope="module")
def closed_loop():
    """Strong feedback (K = 3) against a strong input disturbance (sigma 0.3, T_c 0.5 s)."""
    log = closed_loop_log(seed=1, duration_s=120, gain=(3.0,) * 4,
                          input_disturbance=(0.3, 0.5), noise=(0.01, 0.01))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        plain = identify([log], IdentifyOptions())
        iv = identify([log], IdentifyOptions(estimator="instrumental"))
    return log, plain, iv


def test_plain_least_squares_biased_on_closed_loop_log(closed_loop):
    _, plain, _ = closed_loop
    # every delay too long by more than 0.05 s, every gain parameter c more than 10 % high
    assert np.all(plain.model.delay_s - TRUE_DELAY > 0.05)
    assert np.all(plain.model.params[C_IDX] / TRUE_PARAMS[C_IDX] - 1 > 0.10)


def test_instrumental_recovers_delays_and_gains(closed_loop):
    _, plain, iv = closed_loop
    # stated tolerance: delays within 0.04 s, c within 10 %, on every axis
    np.testing.assert_allclose(iv.model.delay_s, TRUE_DELAY, atol=0.04)
    np.testing.assert_allclose(iv.model.params[C_IDX], TRUE_PARAMS[C_IDX], rtol=0.10)
    assert np.abs(iv.model.delay_s - TRUE_DELAY).mean() \
        < 0.3 * np.abs(plain.model.delay_s - TRUE_DELAY).mean()
    assert iv.identifiability["estimator"] == "instrumental"
    assert min(iv.identifiability["first_stage_r2"].values()) > 0.5


def test_noise_free_closed_loop_is_exact_for_both():
    """Without a disturbance feedback biases nothing: both estimators find the truth."""
    log = closed_loop_log(seed=2, duration_s=60, input_disturbance=(1e-9, 1.0))
    for est in ("least_squares", "instrumental"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DataWarning)
            r = identify([log], IdentifyOptions(estimator=est))
        np.testing.assert_allclose(r.model.delay_s, TRUE_DELAY, atol=0.01)
        np.testing.assert_allclose(r.model.params[C_IDX], TRUE_PARAMS[C_IDX], rtol=0.01)


def test_laguerre_dc_gains_alternate():
    """Each all-pass stage (s - a)/(s + a) has DC gain -1: a step settles at (-1)^k."""
    t = np.linspace(0.0, 30.0, 3001)
    out = laguerre(t, np.ones_like(t), pole=3.0, order=5)
    np.testing.assert_allclose([o[-1] for o in out], [1, -1, 1, -1, 1], atol=1e-6)


def test_log_without_desired_trajectory_refused():
    d = closed_loop_flight(duration_s=20, seed=3)
    log = make_flight_log("nodes.csv", d["t"], d["eta"], d["mu_ref"], mu=d["mu"])
    with pytest.raises(LogError, match=r"nodes.csv: identify.estimator instrumental needs the "
                                       r"desired trajectory"):
        identify([log], IdentifyOptions(estimator="instrumental"))


def test_constant_desired_yaw_keeps_least_squares_with_warning():
    d = closed_loop_flight(duration_s=60, seed=4, input_disturbance=(0.05, 0.5))
    des = d["desired"].copy()
    des[:, 3] = 0.0                                   # yaw regulated, never commanded
    log = make_flight_log("cl.csv", d["t"], d["eta"], d["mu_ref"], mu=d["mu"], desired=des)
    _, r2 = first_stage(log)
    assert r2[3] == pytest.approx(0.0, abs=1e-12)
    with pytest.warns(DataWarning, match=r"axis omega: the desired trajectory explains 0% of its"):
        iv = identify([log], IdentifyOptions(estimator="instrumental"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        plain = identify([log], IdentifyOptions())
    assert iv.identifiability["least_squares_axes"] == ["omega"]
    assert iv.model.delay_s[3] == plain.model.delay_s[3]
    assert iv.model.params[17] == plain.model.params[17]


def test_instrumental_needs_diagonal_structure(tmp_path):
    (tmp_path / "x.csv").write_text("t\n")          # exists: the error is the structure's
    (tmp_path / "r.yaml").write_text("name: a\nidentify: {logs: [x.csv], estimator: "
                                     "instrumental, structure: second_order}\n")
    code, _, err = run_cli("identify", tmp_path / "r.yaml", "--out", tmp_path / "o")
    assert code == 2 and "identify.estimator: instrumental is implemented for structure " \
        "diagonal, not second_order" in err


@needs_m100
def test_m100_closed_loop_flight_with_and_without_instrument(tmp_path):
    """The real closed-loop flight -> Test4 (figures in the report of issue 10, item 4)."""
    recipe = yaml.safe_load((ROOT / "recipes" / "m100_closed_loop.yaml").read_text())
    for entry in recipe["identify"]["logs"]:
        entry["path"] = str(M100 / entry["path"].rsplit("/", 1)[-1])
    recipe["identify"]["validation_logs"] = [str(M100 / "Test4.mat")]
    out = {}
    for est in ("least_squares", "instrumental"):
        recipe["identify"]["estimator"] = est
        (tmp_path / f"{est}.yaml").write_text(yaml.safe_dump(recipe))
        code, _, err = run_cli("identify", tmp_path / f"{est}.yaml", "--out", tmp_path / est)
        assert code == 0, err
        out[est] = yaml.safe_load((tmp_path / est / "model.yaml").read_text())
        assert out[est]["estimator"] == est
    ls, iv = (np.array([out[e]["delay_s"][a] for a in ("u_l", "u_m", "u_n", "omega")])
              for e in ("least_squares", "instrumental"))
    np.testing.assert_allclose(ls, [0.352, 0.299, 0.239, 0.425], atol=0.002)
    # psi_d is constant on this flight: yaw has no instrument and keeps least squares
    assert iv[3] == ls[3]
    assert "axis omega: the desired trajectory explains 0%" in err
    # forward: from 0.352 s to within 0.03 s of the open-loop flights' 0.20-0.24 s
    assert 0.17 <= iv[0] <= 0.27
