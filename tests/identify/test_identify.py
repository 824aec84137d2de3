import warnings

import numpy as np
import pytest
from helpers import M100, needs_m100

from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.identify.freerun import fit_metrics, pooled_metrics
from quadsyn.identify.lsq import fit_row, newey_west_covariance
from quadsyn.logs.flightlog import DataWarning
from quadsyn.logs.readers import read_log
from quadsyn.models.velocity import DIAGONAL, PARAM_NAMES, VelocityModel, param_index
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS, synthetic_log

DIAG = [param_index(n) for n in DIAGONAL]
OFF_DIAG = [i for i, n in enumerate(PARAM_NAMES) if n not in DIAGONAL]


def rel_err(p):
    return np.abs(p[DIAG] - TRUE_PARAMS[DIAG]) / TRUE_PARAMS[DIAG]


def test_recovers_known_parameters_without_noise():
    logs = [synthetic_log(f"s{s}", duration_s=60, rate_hz=30, seed=s) for s in (1, 2)]
    r = identify(logs, IdentifyOptions())
    assert rel_err(r.model.params).max() < 0.01
    np.testing.assert_allclose(r.model.delay_s, TRUE_DELAY, atol=0.02)
    assert set(r.estimated) == {f"p{i + 1}" for i in DIAG}


def test_recovers_known_parameters_with_noise_and_jitter():
    logs = [synthetic_log(f"s{s}", duration_s=60, rate_hz=30, seed=s, jitter=0.3,
                          noise=(0.03, 0.02)) for s in (3, 4)]
    r = identify(logs, IdentifyOptions())
    assert rel_err(r.model.params).max() < 0.03
    np.testing.assert_allclose(r.model.delay_s, TRUE_DELAY, atol=0.02)
    # the standard errors are honest: the truth lies within 4 of them
    for i in DIAG:
        assert abs(r.model.params[i] - TRUE_PARAMS[i]) < 4 * r.stderr[f"p{i + 1}"]


def test_least_squares_alone_recovers_parameters_with_known_delay():
    log = synthetic_log(duration_s=60, rate_hz=50, seed=5)
    opts = IdentifyOptions(delay=dict(zip(("u_l", "u_m", "u_n", "omega"), TRUE_DELAY)),
                           refine="none")
    r = identify([log], opts)
    assert rel_err(r.model.params).max() < 0.01


def test_full_structure_reports_what_offsets_cannot_identify():
    log = synthetic_log(duration_s=40, rate_hz=30, seed=6)
    r = identify([log], IdentifyOptions(structure="full", refine="none"))
    # offsets zero: only the 8 diagonal parameters enter, the rest are reported, and zero
    assert len(r.estimated) == 8
    assert any("p16" in n and "zero in the data" in n for n in r.identifiability["notes"])
    assert np.all(r.model.params[OFF_DIAG] == 0)


def test_full_structure_with_offsets_merges_p16_p17():
    p = TRUE_PARAMS.copy()
    p[OFF_DIAG] = 0.02
    model = VelocityModel(p, np.zeros(4), dx=0.1, dy=0.05)
    log = synthetic_log(duration_s=40, rate_hz=50, seed=7, model=model)
    r = identify([log], IdentifyOptions(structure="full", refine="none", delay="none",
                                        dx=0.1, dy=0.05))
    assert "p17" not in r.estimated and "p16" in r.estimated
    assert any("p16, p17 multiply the same regressor" in n for n in r.identifiability["notes"])
    assert r.identifiability["max_identifiable"] == 17
    # the exact-derivative regressors recover the diagonal parameters
    assert rel_err(r.model.params).max() < 0.02


def test_unexcited_axis_warns():
    log = synthetic_log(duration_s=30, rate_hz=30, seed=8)
    mu_ref = log.mu_ref.copy()
    mu_ref[:, 2] = 0.0
    from dataclasses import replace
    with pytest.warns(DataWarning, match=r"axis u_n: its command u_n_ref never moved"):
        identify([replace(log, mu_ref=mu_ref)], IdentifyOptions(refine="none", delay="none"))


def test_newey_west_without_lags_is_the_white_sandwich():
    rng = np.random.default_rng(0)
    J = rng.standard_normal((500, 2))
    r = rng.standard_normal(500)
    H = np.linalg.inv(J.T @ J)
    expect = H @ (J.T * r ** 2) @ J @ H
    np.testing.assert_allclose(newey_west_covariance(J, r, lags=0), expect)


def test_fit_row_drops_zero_column():
    x = np.linspace(0, 1, 50)
    Phi = np.column_stack([x, np.zeros(50), np.ones(50)])
    fit = fit_row(Phi, 2 * x + 3, ["a", "b", "c"])
    np.testing.assert_allclose(fit.estimate, [2, 0, 3], atol=1e-12)
    assert list(fit.estimated) == [True, False, True]
    assert "b: its regressor is zero" in fit.notes[0]


def test_fit_metrics_hand_values():
    y = np.array([[0.0] * 4, [2.0] * 4])
    m = fit_metrics(y, y + np.array([[1.0, 0, 0, 0], [1.0, 0, 0, 0]]))
    assert m["rmse"]["u_l"] == pytest.approx(1.0)
    # |err| = sqrt(2), |y - mean| = sqrt(2) -> fit 0 %
    assert m["fit_percent"]["u_l"] == pytest.approx(0.0)
    assert m["fit_percent"]["u_m"] == pytest.approx(100.0)


@needs_m100
def test_m100_test2_to_test4_beats_the_published_model():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        train = [read_log(M100 / "Test2.mat")]
        val = [read_log(M100 / "Test4.mat")]
    r = identify(train, IdentifyOptions())
    m, _ = pooled_metrics(r.model, val)
    rmse = np.array(list(m["rmse"].values()))
    authors = np.array([0.146, 0.096, 0.081, 0.046])
    assert rmse.mean() <= 0.95 * authors.mean()
    assert np.all(rmse <= 1.10 * authors)
    assert np.all((0.05 < r.model.delay_s) & (r.model.delay_s < 0.35))
