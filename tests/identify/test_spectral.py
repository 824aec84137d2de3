"""The Whittle fits of quadsyn.identify.spectral recover known processes from synthetic logs."""

import numpy as np
import pytest

from quadsyn.identify import spectral as sp
from quadsyn.logs.flightlog import FlightLog
from quadsyn.sim.disturbances import gauss_markov
from quadsyn.sim.sensors import DriftingSensor

H = 1 / 30


def _log(t, eta, mu, mu_ref):
    return FlightLog("synthetic", t, eta, mu, mu_ref)


def _drift_logs(sigma_r, tau_r, white, n_logs=4, T=120.0, seed=1):
    """Logs whose position reads the integrated velocity plus white noise and a GM-rate drift
    (eq. S2), generated independently of the code under test (sample-by-sample recursion); the
    heading has white noise only (its drift would rotate x and y)."""
    rng = np.random.default_rng(seed)
    n = int(T / H)
    t = np.arange(n) * H
    logs = []
    for _ in range(n_logs):
        mu = np.column_stack([np.sin(0.3 * t + rng.uniform(0, 6)) for _ in range(4)]) * 0.5
        mu[:, 3] *= 0.2
        psi = np.cumsum(mu[:, 3]) * H
        c, s = np.cos(psi), np.sin(psi)
        v = np.column_stack([c * mu[:, 0] - s * mu[:, 1], s * mu[:, 0] + c * mu[:, 1],
                             mu[:, 2]])
        a = np.exp(-H / tau_r)
        r = sigma_r * rng.standard_normal(4)
        b = np.zeros(4)
        p = np.zeros((n, 4))
        pos = np.zeros(3)
        for k in range(n):
            p[k, :3] = pos + b[:3] + white * rng.standard_normal(3)
            p[k, 3] = psi[k] + 0.1 * white * rng.standard_normal()   # heading without drift
            pos = pos + H * 0.5 * (v[k] + v[min(k + 1, n - 1)])          # trapezoid
            b = b + H * r
            r = a * r + sigma_r * np.sqrt(1 - a * a) * rng.standard_normal(4)
        logs.append(_log(t, p, mu, mu.copy()))
    return logs


def test_position_drift_recovered():
    logs = _drift_logs(sigma_r=0.08, tau_r=5.0, white=0.01)
    fit = sp.fit_position_sensing(logs, H)
    for a in ("x", "y"):
        slow = fit[a]["drift_rate"][-1]
        assert slow["sigma"] == pytest.approx(0.08, rel=0.35)
        assert slow["tau_c_s"] == pytest.approx(5.0, rel=0.6)
        assert fit[a]["white_std"] == pytest.approx(0.01, rel=0.25)
        assert np.max(np.abs(fit[a]["velocity_lag_s"])) <= 0.02      # no lag generated


def test_input_disturbance_recovered():
    """mu of a first-order axis driven by a known GM input disturbance plus white noise."""
    from quadsyn.models.velocity import VelocityModel
    m, c = 0.3, 0.9
    p = np.zeros(18)
    p[[0, 2, 4, 7]] = m
    p[[8, 10, 12, 17]] = c
    model = VelocityModel(params=p, delay_s=np.zeros(4))
    rng = np.random.default_rng(3)
    n = int(200 / H)
    t = np.arange(n) * H
    logs = []
    for _ in range(3):
        u = np.repeat(rng.uniform(-0.5, 0.5, (n // 60 + 1, 4)), 60, axis=0)[:n]
        d = np.column_stack([gauss_markov(n, H, 0.1, 1.5, rng)[:, 0] for _ in range(4)])
        a = np.exp(-c * H / m)
        mu = np.zeros((n, 4))
        for k in range(n - 1):                   # exact zero-order hold of u + d
            mu[k + 1] = a * mu[k] + (1 - a) * (u[k] + d[k]) / c
        meas = mu + 0.01 * rng.standard_normal(mu.shape)
        logs.append(_log(t, np.zeros((n, 4)), meas, u))
    fit = sp.fit_input_disturbance(model, logs, H)
    for a in ("u_l", "u_m"):
        comps = fit[a]["components"]
        assert len(comps) >= 1
        main = max(comps, key=lambda q: q["sigma"])
        assert main["sigma"] == pytest.approx(0.1, rel=0.3)
        assert main["tau_c_s"] == pytest.approx(1.5, rel=0.5)
        assert fit[a]["velocity_noise_std"] == pytest.approx(0.01, rel=0.3)


def test_white_only_residual_selects_no_component():
    from quadsyn.models.velocity import VelocityModel
    p = np.zeros(18)
    p[[0, 2, 4, 7]] = 0.3
    p[[8, 10, 12, 17]] = 0.9
    model = VelocityModel(params=p, delay_s=np.zeros(4))
    rng = np.random.default_rng(5)
    n = int(120 / H)
    t = np.arange(n) * H
    logs = [_log(t, np.zeros((n, 4)), 0.02 * rng.standard_normal((n, 4)), np.zeros((n, 4)))
            for _ in range(2)]
    fit = sp.fit_input_disturbance(model, logs, H)
    assert all(fit[a]["components"] == [] for a in fit)
    assert fit["u_l"]["velocity_noise_std"] == pytest.approx(0.02, rel=0.1)


def test_drifting_sensor_statistics():
    """The sensor's drift increments over W seconds have the variance of an integrated GM
    rate: 2 sigma^2 T^2 (W/T - 1 + e^{-W/T}) (closed form)."""
    sigma, T, W = 0.1, 4.0, 10.0
    block = {"position": {a: {"white_std": 0.0, "drift_rate": [{"sigma": sigma, "tau_c_s": T}]}
                          for a in ("x", "y", "z", "psi")},
             "velocity_std": {a: 0.0 for a in ("u_l", "u_m", "u_n", "omega")}}
    k = int(W / H)
    incs = []
    for seed in range(300):
        s = DriftingSensor(block, H, np.random.default_rng(seed))
        ys = [s(np.zeros(8))[:4] for _ in range(k + 1)]
        incs.append(ys[-1] - ys[0])
    var = np.var(np.array(incs)[:, :2])
    expect = 2 * sigma ** 2 * T ** 2 * (W / T - 1 + np.exp(-W / T))
    assert var == pytest.approx(expect, rel=0.15)


def test_bad_sensing_block_is_a_recipe_error():
    from quadsyn.errors import RecipeError
    from quadsyn.sim.perturbations import PlantOptions, realize, streams
    opts = PlantOptions(sensing="identified")
    with pytest.raises(RecipeError, match="sensing block should give"):
        realize(opts, streams(np.random.SeedSequence(0)), 10, 0.01, H, 0.1, None,
                {"position": {}})
