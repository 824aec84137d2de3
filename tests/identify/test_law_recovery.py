"""Law recovery (quadsyn.identify.law_recovery): known gains back from flights of quadsyn's own
controllers, the real M100 closed-loop flight, and logs that follow no law."""

import math
import warnings

import numpy as np
import pytest
from helpers import LAW_C, LAW_GAINS, LAW_M, LAW_T, M100, law_log

from quadsyn.identify.law_recovery import (
    backward_rate,
    recover_law,
    residual_stats,
    summary,
)
from quadsyn.logs.flightlog import make_flight_log

AXES = ("u_l", "u_m", "u_n", "omega")
G = {k: np.array(v) for k, v in LAW_GAINS.items()}
M, C = np.array(LAW_M), np.array(LAW_C)
# stated tolerances on the synthetic flights (sensor noise 0.01, command noise 0.003 m/s,
# a start-up glitch of 0.15 m/s on u_l, 40 s at 30 Hz): the gains that the linear part of a
# law fixes (K1, M, C) within 1 %, the saturations and K3 (through tanh) within 3 %
TIGHT, LOOSE = 0.01, 0.03


def rel(a, b):
    return np.abs(np.asarray(a) / np.asarray(b) - 1.0)


def test_residual_stats_hand_value():
    # residual 0.01 everywhere on u_l against a logged signal of magnitude 1: rms = p99 = max =
    # 0.01, ratio 1 %; u_m residual 0.1 of 1: 10 %, above 5 %, so not recovered, worst u_m
    r = np.zeros((200, 4))
    r[:, 0], r[:, 1] = 0.01, 0.1
    s = residual_stats(r, np.ones((200, 4)))
    assert s["axes"]["u_l"]["rms"] == pytest.approx(0.01)
    assert s["axes"]["u_l"]["p99_ratio"] == pytest.approx(0.01) and s["axes"]["u_l"]["passed"]
    assert not s["axes"]["u_m"]["passed"] and s["worst_axis"] == "u_m"
    assert not s["recovered"] and s["worst_p99_ratio"] == pytest.approx(0.1)


def test_backward_rate_hand_value():
    mc = np.array([[0.0] * 4, [0.1, 0.2, 0.3, 0.4], [0.1, 0.0, 0.3, 1.0]])
    np.testing.assert_allclose(backward_rate(mc, 0.1),
                               [[0, 0, 0, 0], [1, 2, 3, 4], [0, -2, 0, 6]], atol=1e-12)


@pytest.mark.parametrize("damping, derivative", [("commanded", "backward_difference"),
                                                 ("measured", "exact")])
def test_known_gains_come_back_from_a_noisy_synthetic_flight(damping, derivative):
    log = law_log(damping=damping, command_derivative=derivative)
    r = recover_law(log, LAW_T)
    k, c = r["kinematic"], r["compensation"]
    assert r["recovered"] and r["law"] == "dynamic_compensation"
    assert k["state_sample"] == "k" and k["fitted_against"].startswith("mu_c")
    assert (c["damping"], c["command_derivative"]) == (damping, derivative)
    assert rel(k["K1"], G["K1"]).max() < TIGHT and rel(k["K2"], G["K2"]).max() < LOOSE
    assert rel(c["M"], M).max() < TIGHT and rel(c["C"], C).max() < TIGHT
    assert rel(c["K3"], G["K3"]).max() < LOOSE and rel(c["K4"], G["K4"]).max() < LOOSE
    assert rel(c["M_K3"], M * G["K3"]).max() < LOOSE
    # the noise sets the residual: p99 of a few times 0.003 against commands of ~1 m/s
    for a in AXES:
        assert 0.003 < c["residual"][a]["p99"] < 0.05
        assert c["residual"][a]["p99_ratio"] < 0.05 and c["residual"][a]["passed"]
    assert all(all(v) for v in c["identifiable"].values())
    # standard errors are small and cover the truth within a few sigmas (K1, M, C)
    assert np.all(np.abs(np.array(c["M"]) - M) < 6 * np.array(c["stderr"]["M"]) + 1e-4)
    assert max(c["structures"][f"{damping}/{derivative}"]["p99_ratio"]) < 0.05


def test_the_start_up_glitch_does_not_bias_the_fit():
    # the same flight with and without the glitch gives the same gains (within 1 %)
    with_glitch = recover_law(law_log(), LAW_T)["compensation"]
    without = recover_law(law_log(transient=False), LAW_T)["compensation"]
    for key in ("M", "C", "K3", "K4"):
        assert rel(with_glitch[key], without[key]).max() < 0.015, key


def test_without_the_kinematic_command_only_mu_ref_is_fitted():
    log = law_log(with_mu_c=False, duration=20.0)
    assert log.mu_c is None
    r = recover_law(log, LAW_T)
    k, c = r["kinematic"], r["compensation"]
    assert r["recovered"] and "only mu_ref can be fitted" in k["fitted_against"]
    assert k["residual"] is None                        # no logged mu_c to compare with
    assert (c["damping"], c["command_derivative"]) == ("commanded", "backward_difference")
    assert rel(k["K1"], G["K1"]).max() < TIGHT and rel(k["K2"], G["K2"]).max() < LOOSE
    assert rel(c["M"], M).max() < TIGHT and rel(c["C"], C).max() < TIGHT
    assert rel(c["M_K3"], M * G["K3"]).max() < LOOSE


def test_a_pure_kinematic_flight_is_reported_as_such():
    r = recover_law(law_log(kind="kinematic"), LAW_T)
    assert r["law"] == "kinematic" and r["recovered"]
    assert "pure kinematic law" in r["compensation"]["skipped"]
    assert rel(r["kinematic"]["K1"], G["K1"]).max() < TIGHT
    assert rel(r["kinematic"]["K2"], G["K2"]).max() < LOOSE


def test_a_saturation_the_log_does_not_excite_is_flagged():
    # K4 = 20 on a flight that starts on a smooth trajectory: |K3 (mu_c - mu) / K4| stays
    # below ~0.01, tanh is linear: K4 is not identified, only M K3, and the result says so.
    # In that regime C mu and C mu_c differ by C (mu_c - mu), which M K3 absorbs: the two
    # dampings are not told apart either (and the result says that too)
    from quadsyn.sim.references import Lissajous
    gains = dict(LAW_GAINS, K4=(20.0, 20.0, 20.0, 20.0))
    ref = Lissajous([1.0, 1.0, 0.3, 0.3], [0.5, 0.9, 0.3, 0.4], [0, 0, 3, 0])
    p, dp, _ = ref.eval(0.0)
    log = law_log(gains=gains, reference=ref, transient=False,
                  x0=(*p, dp[0], dp[1], dp[2], dp[3]))
    c = recover_law(log, LAW_T)["compensation"]
    assert c["identifiable"]["K4"] == [False] * 4
    assert all(c["identifiable"]["M"]) and rel(c["M"], M).max() < TIGHT
    assert any("K4[u_l] not identified" in n and "only M K3 = " in n for n in c["notes"])
    assert not c["structure_distinguished"]
    assert any("not clearly distinguished" in n for n in c["notes"])
    # what the log does identify: M K3 (commanded) or M K3 + C (measured damping)
    expect = M * G["K3"] + (C if c["damping"] == "measured" else 0.0)
    assert rel(c["M_K3"], expect).max() < LOOSE


def test_commands_that_follow_no_law_are_not_recovered():
    rng = np.random.default_rng(5)
    clean = law_log(transient=False)

    def with_(**changes):
        kw = dict(mu=clean.mu, desired=clean.desired, desired_rate=clean.desired_rate,
                  mu_c=clean.mu_c)
        kw.update(changes)
        mu_ref = kw.pop("mu_ref", clean.mu_ref)
        return make_flight_log("random", clean.t, clean.eta, mu_ref, **kw)
    random_ref = rng.uniform(-1, 1, clean.mu_ref.shape)
    r = recover_law(with_(mu_ref=random_ref), LAW_T)
    assert not r["recovered"] and r["kinematic"]["recovered"]
    assert not r["compensation"]["recovered"]
    assert r["compensation"]["worst_p99_ratio"] > 0.5           # nowhere near 5 %
    r = recover_law(with_(mu_ref=random_ref, mu_c=rng.uniform(-1, 1, clean.mu_c.shape)),
                    LAW_T)
    assert not r["kinematic"]["recovered"] and not r["recovered"]
    short = law_log(transient=False, duration=10.0, with_mu_c=False)   # the joint fit: 10 s
    r = recover_law(make_flight_log("random", short.t, short.eta,
                                    rng.uniform(-1, 1, short.mu_ref.shape), mu=short.mu,
                                    desired=short.desired, desired_rate=short.desired_rate),
                    LAW_T)
    assert not r["recovered"] and r["law"] == "dynamic_compensation"
    assert r["compensation"]["worst_p99_ratio"] > 0.5
    text = "\n".join(summary(r))
    assert "NOT recovered" in text and "above the threshold" in text
    from quadsyn.controllers.flown_law import _refusal
    assert "c.log: the kinematic + compensation (fitted together against mu_ref) law is not " \
           "recovered from random: on axis" in str(_refusal("c", r))


# -- the real M100 closed-loop flight -------------------------------------------------------
EXP1 = M100 / "T_MinNorma_UAV_DinInv_Real_exp1.mat"
needs_exp1 = pytest.mark.skipif(not EXP1.is_file(), reason="real M100 logs not found in "
                                "../shared/data")
EXP1_VARIABLES = {"dt": "dt", "t": "t", **{c: f"h[{i}]" for i, c in enumerate("x y z psi".split())},
                  **{c: f"v[{i}]" for i, c in enumerate(AXES)},
                  **{f"{c}_ref": f"vref[{i}]" for i, c in enumerate(AXES)},
                  **{f"{c}_c": f"vc[{i}]" for i, c in enumerate(AXES)},
                  **{f"{c}_d": f"hd[{i}]" for i, c in enumerate("x y z psi".split())},
                  **{f"{c}_d_dot": f"hd_p[{i}]" for i, c in enumerate("x y z psi".split())}}
# the flight computer's model as stated (rounded to 3 digits) with the gains of the task
M_STATED = np.array([0.326, 0.379, 0.414, 0.230])
C_STATED = np.array([0.762, 0.828, 0.844, 1.039])


def exp1_log(mapped=EXP1_VARIABLES):
    from quadsyn.logs.readers import read_log
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                  # h and v are one sample longer
        return read_log(EXP1, "mat", None, "nominal", variables=dict(mapped))


def exp1_by_hand():
    """The flown law's numbers straight from the .mat (independent of quadsyn): eq. 25's
    residual for K2 = [2, 2, 1, 1] and [1, 1, 1, 1] (K1 = 1), and the flight computer's M, C
    by linear least squares of vref on (vcp + tanh(vc - v), vc) per axis."""
    import scipy.io as sio
    d = sio.loadmat(EXP1)
    n = d["t"].shape[1]
    h, v = d["h"][:, :n].astype(float), d["v"][:, :n].astype(float)
    hd, hdp, vc, vref = (d[k].astype(float) for k in ("hd", "hd_p", "vc", "vref"))
    e = hd - h
    e[3] = np.arctan2(np.sin(e[3]), np.cos(e[3]))
    c, s = np.cos(h[3]), np.sin(h[3])
    p99 = {}
    for name, K2 in (("2211", np.array([2.0, 2, 1, 1])), ("1111", np.ones(4))):
        w = hdp + K2[:, None] * np.tanh(e / K2[:, None])          # eq. 25, K1 = 1
        law = np.vstack([c * w[0] + s * w[1], -s * w[0] + c * w[1], w[2], w[3]])
        p99[name] = np.percentile(np.abs(vc - law), 99, axis=1)
    vcp = np.zeros_like(vc)
    vcp[:, 1:] = (vc[:, 1:] - vc[:, :-1]) * 30.0                   # backward difference
    mc = np.array([np.linalg.lstsq(np.column_stack([vcp[j] + np.tanh(vc[j] - v[j]), vc[j]]),
                                   vref[j], rcond=None)[0] for j in range(4)])
    return p99, mc[:, 0], mc[:, 1]


@needs_exp1
def test_the_real_m100_flight_law_is_recovered():
    r = recover_law(exp1_log(), 1 / 30)
    k, c = r["kinematic"], r["compensation"]
    assert r["recovered"] and r["law"] == "dynamic_compensation"
    assert k["state_sample"] == "k"                     # the current pose, no prediction
    assert r["desired_rate"].startswith("logged")
    np.testing.assert_allclose(k["K1"], 1.0, rtol=0.02)
    # K2 is [1, 1, 1, 1], not the [2, 2, 1, 1] of the task: by hand, [2, 2, 1, 1] leaves a p99
    # of 0.027 m/s on u_l (the "initial transient": the large first errors, where tanh
    # saturates), [1, 1, 1, 1] leaves the single-precision rounding of the file
    p99, m_ls, c_ls = exp1_by_hand()
    assert 0.02 < p99["2211"][0] < 0.035 and p99["1111"].max() < 1e-6
    np.testing.assert_allclose(k["K2"], 1.0, rtol=0.02)
    np.testing.assert_allclose(c["M"], M_STATED, rtol=0.02)
    np.testing.assert_allclose(c["C"], C_STATED, rtol=0.02)
    np.testing.assert_allclose(np.array(c["K3"]) * c["M"], M_STATED, rtol=0.02)
    np.testing.assert_allclose(c["M"], m_ls, rtol=1e-5)      # the hand least squares
    np.testing.assert_allclose(c["C"], c_ls, rtol=1e-5)
    np.testing.assert_allclose(c["K3"], 1.0, rtol=1e-4)
    np.testing.assert_allclose(c["K4"], 1.0, rtol=1e-3)
    assert (c["damping"], c["command_derivative"]) == ("commanded", "backward_difference")
    assert c["structure_distinguished"] and c["runner_up"]["structure"] == \
        "measured/backward_difference"
    # residuals: the file's single precision (vc, vref of ~1 m/s stored as float32)
    for part in (k, c):
        for a in AXES:
            res = part["residual"][a]
            assert res["p99"] < 1e-6 and res["max"] < 3e-7 and res["rms_relative"] < 1e-6
            assert res["p99_logged"] > 0.5
    # the exact derivative does not explain vref: 17-20 % on the linear axes
    assert min(c["structures"]["commanded/exact"]["p99_ratio"][:3]) > 0.1
    assert "5 %" in r["rule"] and r["threshold"] == 0.05


@needs_exp1
def test_the_real_m100_flight_without_its_kinematic_command():
    mapped = {k: v for k, v in EXP1_VARIABLES.items() if not k.endswith("_c")}
    r = recover_law(exp1_log(mapped), 1 / 30)
    k, c = r["kinematic"], r["compensation"]
    assert r["recovered"] and "only mu_ref can be fitted" in k["fitted_against"]
    np.testing.assert_allclose(k["K1"], 1.0, rtol=0.02)
    np.testing.assert_allclose(k["K2"], 1.0, rtol=0.02)
    np.testing.assert_allclose(c["M"], M_STATED, rtol=0.02)
    np.testing.assert_allclose(c["C"], C_STATED, rtol=0.02)
    assert (c["damping"], c["command_derivative"]) == ("commanded", "backward_difference")
    assert c["worst_p99_ratio"] < 1e-4
    assert math.isfinite(c["stderr"]["M"][0])
