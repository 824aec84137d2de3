from dataclasses import replace

import numpy as np
import pytest
from helpers import M100, needs_m100

from quadsyn.identify.baselines import arx_fit, arx_free_run, baselines
from quadsyn.synthetic import synthetic_log


def test_arx_recovers_an_arx_system_exactly():
    log = synthetic_log(duration_s=30, seed=2)
    theta = np.array([1.5, -0.6, 0.05, 0.05])
    mu = log.mu.copy()
    for i in range(4):
        y, u = np.zeros(log.n), log.mu_ref[:, i]
        for k in range(2, log.n):           # y[k] = a1 y[k-1] + a2 y[k-2] + b1 u[k-1] + b2 u[k-2]
            y[k] = theta[0] * y[k - 1] + theta[1] * y[k - 2] + theta[2] * u[k - 1] \
                + theta[3] * u[k - 2]
        mu[:, i] = y
    arx_log = replace(log, mu=mu)
    for i in range(4):
        th = arx_fit([arx_log], i)
        np.testing.assert_allclose(th, theta, atol=1e-9)
        np.testing.assert_allclose(arx_free_run(th, arx_log, i), mu[:, i], atol=1e-9)


def test_command_baseline_is_the_command():
    log = synthetic_log(duration_s=20, seed=3)
    b = baselines([log], [log])
    expect = np.sqrt(np.mean((log.mu - log.mu_ref) ** 2, axis=0))
    np.testing.assert_allclose(list(b["command"]["validation"]["rmse"].values()), expect)


@needs_m100
def test_m100_test2_to_test4_baselines_match_the_issue_figures():
    import warnings

    from quadsyn.logs.flightlog import DataWarning
    from quadsyn.logs.readers import read_log
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        b = baselines([read_log(M100 / "Test2.mat")], [read_log(M100 / "Test4.mat")])
    arx = b["arx22"]["validation"]["rmse"]
    assert arx["u_l"] == pytest.approx(0.114, abs=0.001)    # SysIdentPy-style ARX, issue 10
    assert arx["u_m"] == pytest.approx(0.091, abs=0.001)
    assert np.mean(list(arx.values())) == pytest.approx(0.0828, abs=0.0005)
