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


def _velocity_model(m=0.3, c=0.9):
    from quadsyn.models.velocity import VelocityModel, diagonal_params
    return VelocityModel(params=diagonal_params([m] * 4, [c] * 4), delay_s=np.zeros(4))


def _disturbed_logs(powers, sigma=0.1, tau=1.5, noise=0.01, T=200.0, seed=3, m=0.3, c=0.9):
    """Logs of first-order axes driven by square-wave commands plus a GM input disturbance of
    std sigma * sqrt(power) (one power per log), measured with white noise; exact ZOH steps."""
    rng = np.random.default_rng(seed)
    n = int(T / H)
    t = np.arange(n) * H
    logs = []
    for pw in powers:
        u = np.repeat(rng.uniform(-0.5, 0.5, (n // 60 + 1, 4)), 60, axis=0)[:n]
        d = np.column_stack([gauss_markov(n, H, sigma * np.sqrt(pw), tau, rng)[:, 0]
                             for _ in range(4)])
        a = np.exp(-c * H / m)
        mu = np.zeros((n, 4))
        for k in range(n - 1):
            mu[k + 1] = a * mu[k] + (1 - a) * (u[k] + d[k]) / c
        logs.append(_log(t, np.zeros((n, 4)), mu + noise * rng.standard_normal(mu.shape), u))
    return logs


def test_input_disturbance_density_recovered():
    """The band density against the GM's one-sided density 4 sigma^2 tau / (1 + (2 pi f tau)^2)
    (closed form), and the noise floor against the generated noise."""
    fit = sp.fit_input_disturbance(_velocity_model(), _disturbed_logs([1, 1, 1]), H)
    for a in ("u_l", "u_m"):
        f, G = np.array(fit[a]["frequency_hz"]), np.array(fit[a]["density"])
        keep = (f > 0.03) & (f < 2.0)
        true = 4 * 0.1 ** 2 * 1.5 / (1 + (2 * np.pi * f[keep] * 1.5) ** 2)
        ratio = np.log(G[keep] / true)
        assert abs(np.mean(ratio)) < 0.15                   # no bias across the bands
        wide = f[keep] > 0.1          # bands of 10+ periodogram bins (few-bin bands scatter)
        assert np.max(np.abs(ratio[wide])) < 0.7            # each band within a factor 2
        assert fit[a]["velocity_noise_std"] == pytest.approx(0.01, rel=0.35)
        assert fit[a]["flight_log_std"] < 0.2               # three alike flights


def test_flight_spread_measured():
    """Flights at 1, 4 and 1/4 of the power: log-std of the power ratios std(log 4^{0,1,-1})."""
    fit = sp.fit_input_disturbance(_velocity_model(), _disturbed_logs([1, 4, 0.25]), H)
    want = np.std(np.log([1, 4, 0.25]), ddof=1)
    assert fit["u_l"]["flight_log_std"] == pytest.approx(want, rel=0.3)


def test_synthesized_process_has_the_density():
    """Variance of the synthesized record = int G df (for a GM density: sigma^2)."""
    f = sp.band_edges(0.005, 0.5 / H)
    G = 4 * 0.2 ** 2 * 1.0 / (1 + (2 * np.pi * f * 1.0) ** 2)
    x = np.concatenate([sp.synthesize(f, G, 6000, H, np.random.default_rng(s))
                        for s in range(20)])
    assert np.var(x) == pytest.approx(0.2 ** 2, rel=0.1)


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


def test_new_flight_is_predictive_t():
    """From 3 flights a new flight's z is t_2 sqrt(4/3): its 95 % quantile is
    2.920 * 1.1547 = 3.372 (tables); from one flight it is 0."""
    rng = np.random.default_rng(0)
    z = np.array([sp.flight_z(3, rng) for _ in range(40000)])
    assert np.quantile(z, 0.95) == pytest.approx(2.920 * np.sqrt(4 / 3), rel=0.05)
    assert sp.flight_z(1, rng) == 0.0
    assert sp.flight_factor(0.5, 0.0) == pytest.approx(np.exp(-0.125))


def test_band_disturbance_block_checked():
    from quadsyn.errors import RecipeError
    from quadsyn.sim.perturbations import disturbance_samples
    ax = {"frequency_hz": [0.1, 1.0], "density": [1e-3, 1e-4], "flight_log_std": 0.2}
    good = {"sample_step_s": H, "flights": 3, "axes": {a: dict(ax) for a in
                                                      ("u_l", "u_m", "u_n", "omega")}}
    x = disturbance_samples(good, 500, 0.01, np.random.default_rng(0))
    assert x.shape == (500, 4) and np.all(np.isfinite(x))
    bad = {**good, "axes": {**good["axes"], "u_n": {**ax, "density": [1e-3, float("nan")]}}}
    with pytest.raises(RecipeError, match="non-negative densities"):
        disturbance_samples(bad, 500, 0.01, np.random.default_rng(0))


def test_sensing_block_with_a_negative_std_is_refused():
    from quadsyn.errors import RecipeError
    from quadsyn.sim.perturbations import PlantOptions, realize, streams
    pos = {a: {"white_std": 0.01, "drift_rate": [{"sigma": 0.1, "tau_c_s": 4.0}]}
           for a in ("x", "y", "z", "psi")}
    pos["y"]["white_std"] = -0.01
    block = {"position": pos, "velocity_std": {a: 0.0 for a in ("u_l", "u_m", "u_n", "omega")}}
    with pytest.raises(RecipeError, match="sensing block should give"):
        realize(PlantOptions(sensing="identified"), streams(np.random.SeedSequence(0)), 10,
                0.01, H, 0.1, None, block)
