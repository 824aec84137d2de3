"""Model adequacy (issue 22, item 3): the residual tests against closed forms and against
their level on synthetic series, the body-frame demand of a reference, and the flags."""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.signal import lfilter

from quadsyn.identify.adequacy import (
    adequacy,
    body_demand,
    cross_test,
    excitation,
    ljung_box,
    prewhitened_cross,
)


def test_ljung_box_by_hand():
    # Q = N (N + 2) r1^2 / (N - 1) = 100 * 102 * 0.01 / 99; chi2 with 2 dof: sf = exp(-Q / 2)
    q, p = ljung_box([1.0, 0.1, 0.0], 100)
    assert q == pytest.approx(100 * 102 * 0.01 / 99)
    assert p == pytest.approx(np.exp(-q / 2))
    s, ps = cross_test([0.1, 0.0], 100)          # S = N sum r^2 = 1, chi2(2)
    assert s == pytest.approx(1.0) and ps == pytest.approx(np.exp(-0.5))


def _log(u, e):
    """A one-axis 'log' whose free-run residual is e (the simulation is zero)."""
    z = np.zeros((u.shape[0], 4))
    mu, mu_ref = z.copy(), z.copy()
    mu[:, 0], mu_ref[:, 0] = e, u
    return SimpleNamespace(mu=mu, mu_ref=mu_ref, n=u.shape[0]), z


def _coloured(rng, n, pole):
    return lfilter([1.0], [1.0, -pole], rng.standard_normal(n))


def test_prewhitening_holds_the_level_the_raw_test_does_not():
    # independent coloured command and residual: the prewhitened test rejects at about its
    # 5 % level, the test on the raw correlations nearly always
    rng = np.random.default_rng(3)
    raw, white = [], []
    for _ in range(200):
        u, e = _coloured(rng, 1500, 0.95), _coloured(rng, 1500, 0.9)
        log, sim = _log(u, e)
        r, n = prewhitened_cross([log], [sim], 0)
        white.append(cross_test(r, n)[1] < 0.05)
        uc, ec = u - u.mean(), e - e.mean()
        r_raw = [uc[:uc.shape[0] - k] @ ec[k:] / np.sqrt((uc @ uc) * (ec @ ec))
                 for k in range(31)]
        raw.append(cross_test(r_raw, 1500)[1] < 0.05)
    assert 0.01 <= np.mean(white) <= 0.10
    assert np.mean(raw) > 0.5


def test_a_residual_that_follows_the_command_is_flagged():
    # the model misses a delayed gain: e[k] = 0.3 u[k - 3] + noise
    rng = np.random.default_rng(0)
    u = _coloured(rng, 2000, 0.9)
    e = 0.3 * np.concatenate([np.zeros(3), u[:-3]]) + 0.1 * rng.standard_normal(2000)
    log, sim = _log(u, e)
    r, n = prewhitened_cross([log], [sim], 0)
    assert cross_test(r, n)[1] < 1e-6


def test_body_demand_of_a_circle_flown_nose_first():
    # x = R cos(wt), y = R sin(wt), heading along the track: u_l = R w, u_m = 0, omega = w
    R, w = 2.0, 0.5
    t = np.linspace(0, 20, 2001)
    psi = w * t + np.pi / 2
    p = np.column_stack([R * np.cos(w * t), R * np.sin(w * t), 0 * t + 1, psi])
    dp = np.column_stack([-R * w * np.sin(w * t), R * w * np.cos(w * t), 0 * t, 0 * t + w])
    d = body_demand(p, dp)
    assert d["u_l"] == pytest.approx([R * w, R * w])
    assert d["u_m"] == pytest.approx([0, 0], abs=1e-12)
    assert d["omega"] == pytest.approx([w, w])


def test_flags_name_the_axis_the_baseline_and_the_scenario():
    rng = np.random.default_rng(1)
    u = _coloured(rng, 600, 0.9)
    log, sim = _log(u, 0.01 * rng.standard_normal(600))
    ranges = excitation([log])
    lo, hi = np.percentile(u, [0.5, 99.5])
    assert ranges["u_l"]["command"] == pytest.approx([lo, hi])
    corr = {"r_ee": [1.0] + [0.0] * 30, "r_ue": [0.0] * 31}
    metrics = {"validation": {"rmse": {"u_l": 0.2, "u_m": 0.1, "u_n": 0.1, "omega": 0.1}},
               "baselines": {"arx22": {"validation": {"rmse": {
                   "u_l": 0.1, "u_m": 0.2, "u_n": 0.2, "omega": 0.2}}},
                   "command": {"validation": {"rmse": {
                       "u_l": 0.3, "u_m": 0.05, "u_n": 0.3, "omega": 0.3}}}},
               "residuals": {"validation": {a: corr for a in ("u_l", "u_m", "u_n", "omega")}}}
    demands = {"fast": {"u_l": [0.0, 10 * hi], "u_m": [0, 0], "u_n": [0, 0], "omega": [0, 0]}}
    out = adequacy(metrics, [log], [sim], ranges, demands)
    assert out["u_l"]["whiteness"]["passed"] and out["u_l"]["whiteness"]["p"] == 1.0
    flags = out["u_l"]["flags"]
    assert flags[0] == "loses to ARX(2, 2) on the validation data (RMSE 0.2 against 0.1)"
    assert flags[1].startswith(f"scenario fast asks for 0 to {10 * hi:.3g} where the "
                               "identification data spans ")
    assert flags[1].endswith(": extrapolated") and len(flags) == 2
    assert out["u_l"]["excitation"]["beyond"] == ["fast"]
    assert out["u_m"]["flags"] == ["loses to response = command on the validation data "
                                   "(RMSE 0.1 against 0.05)"]
    assert out["u_n"]["flags"] == [] and out["omega"]["flags"] == []
