import math

import numpy as np
import pytest
from helpers import M100

from quadsyn.controllers.baseline import DynamicCompensationController, KinematicController
from quadsyn.controllers.delay import DelayPredictor
from quadsyn.controllers.laws import kinematic_law, kinematic_law_rate, lyapunov_halfspace
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import Lissajous, Steps
from quadsyn.sim.rk4 import DelayedHold, rk4_step
from quadsyn.synthetic import TRUE_PARAMS

K1, K2 = np.ones(4), np.array([2.0, 2, 2, 10])
TABLE2 = Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0])


def test_kinematic_law_hand_value():
    # psi = 90 deg, 1 m error in x only, no feedforward: v_x = K2 tanh(K1 e / K2) = 2 tanh(1/2);
    # in the body frame (facing +y) that is a sideways command u_m = -v_x
    eta = np.array([0.0, 0.0, 0.0, math.pi / 2])
    u = kinematic_law(eta, np.array([1.0, 0, 0, math.pi / 2]), np.zeros(4), K1, K2)
    np.testing.assert_allclose(u, [0.0, -2 * math.tanh(0.5), 0.0, 0.0], atol=1e-12)


def test_kinematic_rate_hand_value():
    # psi = 0, 1 m error in x, turning at omega = 0.5 on a still reference: v = (2 tanh(1/2), 0, 0,
    # 0), v_dot = K1 sech^2(0) (0 - omega) on yaw only = (0, 0, 0, -0.5); the rotating frame adds
    # omega (-cos psi v_x) = -tanh(1/2) to u_m
    mu_c, rate = kinematic_law_rate(np.zeros(4), np.array([0, 0, 0, 0.5]),
                                    np.array([1.0, 0, 0, 0]), np.zeros(4), np.zeros(4), K1, K2)
    np.testing.assert_allclose(mu_c, [2 * math.tanh(0.5), 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(rate, [0, -math.tanh(0.5), 0, -0.5], atol=1e-15)


def test_lyapunov_halfspace_hand_value():
    # axis u_l only: mu = 1, mu_c = 0 (mu_tilde = -1), mu_c_dot = 0, m = 0.24, c = 0.9, gains 1:
    # V_dot(u) = -(0 - (u - 0.9) / 0.24) = -3.75 + u / 0.24, V_dot(u_aux) = tanh(-1)
    m, c = np.array([0.24, 0.23, 0.34, 0.19]), np.array([0.9, 0.94, 0.94, 1.05])
    mu = np.array([1.0, 0, 0, 0])
    a, b, u_aux = lyapunov_halfspace(mu, np.zeros(4), np.zeros(4), np.ones(4), np.ones(4),
                                     np.ones(4), 0.0, m, c)
    np.testing.assert_allclose(a, [1 / 0.24, 0, 0, 0], rtol=1e-15)
    assert b == pytest.approx(3.75 + math.tanh(-1.0), rel=1e-15)
    np.testing.assert_allclose(u_aux, [0.24 * math.tanh(-1.0) + 0.9, 0, 0, 0], rtol=1e-15)
    assert a @ u_aux == pytest.approx(b, rel=1e-14)      # rho = 0: u_aux on the boundary
    # rho = 0.5 asks only half the auxiliary decrease: b grows by |V_dot(u_aux)| / 2
    b_half = lyapunov_halfspace(mu, np.zeros(4), np.zeros(4), np.ones(4), np.ones(4),
                                np.ones(4), 0.5, m, c)[1]
    assert b_half - b == pytest.approx(-0.5 * math.tanh(-1.0), rel=1e-14)


def test_kinematic_law_with_offsets_inverts_the_jacobian():
    from quadsyn.models.velocity import jacobian
    eta = np.array([0.3, -0.2, 1.0, 0.4])
    deta = np.array([0.5, 0.1, -0.2, 0.3])
    u = kinematic_law(eta, eta, deta, K1, K2, dx=0.2, dy=-0.1)   # zero error: pure feedforward
    np.testing.assert_allclose(jacobian(0.4, 0.2, -0.1) @ u, deta, atol=1e-12)


def test_kinematic_rate_matches_finite_difference_along_a_trajectory():
    model = VelocityModel(TRUE_PARAMS)
    x = np.array([0.4, -0.3, 1.2, 0.5, 0.3, -0.1, 0.2, 0.4])
    u_ref = np.array([0.2, 0.1, -0.1, 0.3])
    t, h = 1.3, 1e-6
    def mu_c_at(tt, xx):
        p, dp, _ = TABLE2.eval(tt)
        return kinematic_law(xx[:4], p, dp, K1, K2)
    p, dp, ddp = TABLE2.eval(t)
    _, rate = kinematic_law_rate(x[:4], x[4:], p, dp, ddp, K1, K2)
    x1 = rk4_step(model.f, x, u_ref, h)
    x0 = rk4_step(model.f, x, u_ref, -h)
    fd = (mu_c_at(t + h, x1) - mu_c_at(t - h, x0)) / (2 * h)
    np.testing.assert_allclose(rate, fd, rtol=1e-6, atol=1e-7)


def test_dynamic_compensation_hand_value():
    # offsets zero, on the reference with mu = mu_c: sigma = mu_c_dot, mu_ref = M mu_c_dot + C mu
    model = VelocityModel(TRUE_PARAMS)
    ctrl = DynamicCompensationController("d", model, K1, K2, np.ones(4), np.ones(4), predict=False)
    ref = Steps([0.0], [[1.0, 2.0, 3.0, 0.0]])
    x = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(ctrl(0.0, x, ref), 0.0, atol=1e-12)
    # on the set point but moving forward at 1 m/s: mu_c = 0, mu_tilde_l = -1,
    # mu_c_dot_l = K1 sech^2(0) (0 - u_l) = -1, sigma_l = -1 + tanh(-1),
    # mu_ref_l = p1 sigma + p9 u_l
    x[4] = 1.0
    u = ctrl(0.0, x, ref)
    assert u[0] == pytest.approx(0.24 * (-1.0 + math.tanh(-1.0)) + 0.90 * 1.0)


def test_delay_predictor_matches_exact_integration():
    model = VelocityModel(TRUE_PARAMS, [0.215, 0.225, 0.157, 0.091])
    T = 1 / 30
    pred = DelayPredictor(model, T)
    H = np.random.default_rng(0).uniform(-1, 1, (pred.K, 4))
    x = np.array([1, 2, 3, 0.5, 0.3, -0.2, 0.1, 0.6])
    X = pred.predict(x, H)
    times = -(np.arange(pred.K)[::-1] + 1.0) * T
    hold = DelayedHold(times, H[::-1], model.delay_s)
    for i in range(4):
        xs, n = x.copy(), 2000
        h = model.delay_s[i] / n
        for k in range(n):
            for a, b, u in hold.pieces(k * h, (k + 1) * h):
                xs = rk4_step(model.f, xs, u, b - a)
        np.testing.assert_allclose(X[i], xs, atol=1e-8)


def _run(ctrl, model, x0=(0, 0, 1, 0, 0, 0, 0, 0), duration=40.0):
    return simulate(model, ctrl, TABLE2, np.array(x0, float), duration, 0.01)


@pytest.mark.parametrize("cls", [KinematicController, DynamicCompensationController])
def test_tracking_error_converges_on_the_nominal_model(cls):
    model = VelocityModel(TRUE_PARAMS)             # no delay: the paper's assumptions hold
    args = (K1, K2) if cls is KinematicController else (K1, K2, np.ones(4), np.ones(4))
    r = _run(cls("c", model, *args, period=0.01), model)
    err = np.linalg.norm(r.error, axis=1)
    assert err[0] > 7.0
    late = err[r.t > 30]
    # kinematic: bounded by the velocity lag it ignores; dynamic: converges much further
    bound = 0.6 if cls is KinematicController else 0.05
    assert late.max() < bound


def test_delay_compensation_restores_the_paper_ordering():
    model = VelocityModel(TRUE_PARAMS, [0.2, 0.22, 0.15, 0.09])
    steady = {}
    for pred in (True, False):
        for cls, args in ((KinematicController, (K1, K2)),
                          (DynamicCompensationController, (K1, K2, np.ones(4), np.ones(4)))):
            r = _run(cls("c", model, *args, predict=pred), model, duration=30)
            steady[(cls.__name__, pred)] = np.abs(r.error[r.t >= 10, :2]).max(axis=0)
    dyn = steady[("DynamicCompensationController", True)]
    kin = steady[("KinematicController", True)]
    assert np.all(dyn < kin)
    # without compensation, the dynamic compensation tracks worse than the kinematic law
    assert np.all(steady[("DynamicCompensationController", False)] >
                  steady[("KinematicController", False)])


@pytest.mark.parametrize("period", [0.01, 0.04, 0.07])
@pytest.mark.parametrize("cls", [KinematicController, DynamicCompensationController])
def test_prediction_of_the_delayed_state_in_closed_loop(cls, period):
    # the state the law sees at t + tau_j against fine integration of the commands it sent
    from helpers import PredictionRecorder, fine_delayed_states
    model = VelocityModel(TRUE_PARAMS, [0.21, 0.21, 0.15, 0.08])
    args = (K1, K2) if cls is KinematicController else (K1, K2, np.ones(4), np.ones(4))
    rec = PredictionRecorder(cls("c", model, *args, period=period))
    simulate(model, rec, TABLE2, np.array([0, 0, 1, 0, 0.5, -0.3, 0.2, 0.4]), 1.0, 0.01)
    sent_t = np.array([c[0] for c in rec.calls])
    sent_u = np.array([c[4] for c in rec.calls])
    worst = max(np.abs(c[2] - fine_delayed_states(model, c[0], c[1], sent_t[:k], sent_u[:k],
                                                  c[0] + model.delay_s)).max()
                for k, c in enumerate(rec.calls[1:], start=1))
    assert worst < 1e-6, f"period {period}: the predicted state is off by {worst:.3g}"


def test_prediction_at_a_period_that_is_not_a_whole_number_of_integration_steps():
    # the simulator samples at the controller's own period (1/30 s at dt = 0.01), splitting the
    # integration steps; sampling every round(period / dt) steps instead put mu(t + tau) off
    # by 0.21 m/s
    test_prediction_of_the_delayed_state_in_closed_loop(KinematicController, 1 / 30)


# -- the law options of dynamic_compensation: damping, model, command_derivative ---------------
M_F = np.array([0.326, 0.379, 0.414, 0.230])       # the M100 flight computer's own model
C_F = np.array([0.762, 0.828, 0.844, 1.039])
FLOWN = {"damping": "commanded", "law_model": (M_F, C_F),
         "command_derivative": "backward_difference"}


def test_commanded_damping_hand_value():
    # mu = (1, 0, 0, 0), mu_c = (0.5, 0, 0, 0), mu_c_dot = 0, gains 1, m = 0.3, c = 0.8:
    # measured: 0.3 tanh(-0.5) + 0.8 * 1; commanded: 0.3 tanh(-0.5) + 0.8 * 0.5
    from quadsyn.controllers.laws import dynamic_compensation_law
    mu, mc = np.array([1.0, 0, 0, 0]), np.array([0.5, 0, 0, 0])
    args = (mu, mc, np.zeros(4), np.ones(4), np.ones(4), np.full(4, 0.3), np.full(4, 0.8))
    assert dynamic_compensation_law(*args)[0] == pytest.approx(0.3 * math.tanh(-0.5) + 0.8)
    assert dynamic_compensation_law(*args, damping="commanded")[0] == pytest.approx(
        0.3 * math.tanh(-0.5) + 0.4)


def test_flown_options_hand_value_over_two_steps():
    # no delay, psi = 0, on a still set point 1 m ahead in x: mu_c = (2 tanh(1/2), 0, 0, 0) at
    # both steps. Step 0 (after reset): mu_c_dot = 0; step 1 at x = 0.9:
    # mu_c_dot_l = (2 tanh(0.55) - 2 tanh(0.5)) / T; u_l = m (mu_c_dot + tanh(mu_c - u_l)) + c mu_c
    # with the flight computer's m, c (not the identified p1, p9)
    model = VelocityModel(TRUE_PARAMS)
    T = 1 / 30
    ctrl = DynamicCompensationController("d", model, K1, [2, 2, 1, 1], np.ones(4), np.ones(4),
                                         period=T, predict=False, **FLOWN)
    ref = Steps([0.0], [[1.0, 0.0, 1.0, 0.0]])
    x = np.array([0.0, 0, 1, 0, 0.2, 0, 0, 0])
    mc0 = 2 * math.tanh(0.5)
    u0 = ctrl(0.0, x, ref)
    assert u0[0] == pytest.approx(M_F[0] * math.tanh(mc0 - 0.2) + C_F[0] * mc0, rel=1e-14)
    x[0] = 0.1
    mc1 = 2 * math.tanh(0.45)
    u1 = ctrl(T, x, ref)
    assert u1[0] == pytest.approx(M_F[0] * ((mc1 - mc0) / T + math.tanh(mc1 - 0.2))
                                  + C_F[0] * mc1, rel=1e-13)
    ctrl.reset()                                            # the first step again: derivative 0
    assert ctrl(0.0, x, ref)[0] == pytest.approx(M_F[0] * math.tanh(mc1 - 0.2) + C_F[0] * mc1,
                                                 rel=1e-14)


@pytest.mark.parametrize("delay", [np.zeros(4), np.array([0.2, 0.22, 0.15, 0.09])])
@pytest.mark.parametrize("options", [{}, FLOWN, {"damping": "commanded"},
                                     {"command_derivative": "backward_difference"}])
def test_numpy_law_equals_the_compiled_step(delay, options):
    # the numpy path (models with offsets take it) honours the options as the CasADi step does
    model = VelocityModel(TRUE_PARAMS, delay)
    a = DynamicCompensationController("a", model, K1, K2, np.ones(4), np.ones(4), **options)
    b = DynamicCompensationController("b", model, K1, K2, np.ones(4), np.ones(4), **options)
    b._step = None                                          # force the numpy law
    ra = simulate(model, a, TABLE2, np.array([0, 0, 1, 0, 0.3, 0, 0, 0.0]), 4.0, 0.01)
    rb = simulate(model, b, TABLE2, np.array([0, 0, 1, 0, 0.3, 0, 0, 0.0]), 4.0, 0.01)
    assert np.abs(ra.control_u).max() > 0.5
    np.testing.assert_allclose(rb.control_u, ra.control_u, rtol=0, atol=1e-11)


def test_offsets_model_with_the_flight_computers_model():
    # offsets: the numpy path; with law_model the diagonals replace M(omega), C(omega):
    # at zero error on a still reference, mu = (0.5, 0, 0, 0): mu_c = 0, first step mu_c_dot = 0,
    # u_l = m tanh(-0.5) + c mu_c = m tanh(-0.5) (commanded damping: C mu_c = 0)
    model = VelocityModel(TRUE_PARAMS, dx=0.1, dy=0.05)
    ctrl = DynamicCompensationController("d", model, K1, K2, np.ones(4), np.ones(4),
                                         predict=False, **FLOWN)
    assert ctrl.step_function is None
    ref = Steps([0.0], [[0.0, 0.0, 1.0, 0.0]])
    u = ctrl(0.0, np.array([0, 0, 1, 0, 0.5, 0, 0, 0]), ref)
    np.testing.assert_allclose(u, [M_F[0] * math.tanh(-0.5), 0, 0, 0], atol=1e-15)


def _dyn_entry(**extra):
    return {"name": "dyn", "type": "dynamic_compensation", "kinematic": "kin",
            "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1], **extra}


@pytest.mark.parametrize("extra, match", [
    ({"damping": "measure"}, r"d\.damping should be one of measured, commanded"),
    ({"command_derivative": "forward"},
     r"d\.command_derivative should be one of exact, backward_difference"),
    ({"model": {"M": [0.3] * 4}}, r"d\.model: missing required key 'C'"),
    ({"model": {"M": [0.3] * 4, "C": [0.8, 0.8, -0.8, 0.8]}},
     r"d\.model\.C should be positive"),
    ({"model": {"M": [0.3] * 3, "C": [0.8] * 4}}, r"d\.model\.M"),
    ({"model": {"M": [0.3] * 4, "C": [0.8] * 4, "K": 1}}, r"d\.model: unknown key 'K'"),
])
def test_law_option_keys_are_checked(extra, match):
    from quadsyn.controllers.base import LoadContext
    from quadsyn.controllers.baseline import DynamicSpec
    from quadsyn.errors import RecipeError
    with pytest.raises(RecipeError, match=match):
        DynamicSpec.parse(_dyn_entry(**extra), "d", LoadContext(earlier={"kin": "kinematic"}))


def test_artifact_keys_and_their_absence():
    from quadsyn.controllers import REGISTRY
    from quadsyn.controllers.base import synthesize_entry
    model = VelocityModel(TRUE_PARAMS, [0.2, 0.22, 0.15, 0.09])
    arts = {"kin": synthesize_entry({"name": "kin", "type": "kinematic", "K1": K1, "K2": K2},
                                    "k", model=model)}
    dflt = synthesize_entry(_dyn_entry(), "d", model=model, artifacts=arts)
    assert (dflt["damping"], dflt["law_model"], dflt["command_derivative"]) == \
        ("measured", None, "exact")
    flown = synthesize_entry(_dyn_entry(damping="commanded", command_derivative=
                                        "backward_difference",
                                        model={"M": M_F.tolist(), "C": C_F.tolist()}),
                             "d", model=model, artifacts=arts)
    assert flown["law_model"] == {"M": M_F.tolist(), "C": C_F.tolist()}
    assert flown["certificate"]["passed"] and "C mu_c" in flown["certificate"]["guarantee"]
    # an artifact written before the keys existed builds the default law
    old = {k: v for k, v in dflt.items() if k not in ("damping", "law_model",
                                                       "command_derivative")}
    runs = [simulate(model, REGISTRY["dynamic_compensation"].build(a), TABLE2,
                     np.array([0, 0, 1, 0, 0, 0, 0, 0.0]), 3.0, 0.01).control_u
            for a in (old, dflt, flown)]
    np.testing.assert_array_equal(runs[0], runs[1])
    assert np.abs(runs[2] - runs[1]).max() > 0.05
    from quadsyn.errors import RecipeError
    with pytest.raises(RecipeError, match=r"controller dyn\.damping should be one of"):
        REGISTRY["dynamic_compensation"].build(dict(dflt, damping="sideways"))


def test_lyapunov_nmpc_refuses_a_flown_auxiliary():
    from quadsyn.controllers.base import synthesize_entry
    from quadsyn.errors import RecipeError
    model = VelocityModel(TRUE_PARAMS)
    arts = {"kin": synthesize_entry({"name": "kin", "type": "kinematic", "K1": K1, "K2": K2},
                                    "k", model=model)}
    arts["dyn"] = synthesize_entry(_dyn_entry(damping="commanded"), "d", model=model,
                                   artifacts=arts)
    with pytest.raises(RecipeError, match=r"n\.lyapunov\.auxiliary: 'dyn' has damping"):
        synthesize_entry({"name": "nmpc", "type": "lyapunov_nmpc", "horizon_s": 1.0,
                          "steps": 20, "Q": [1] * 4, "R": [0.1] * 4, "u_min": [-3] * 4,
                          "u_max": [3] * 4, "lyapunov": {"auxiliary": "dyn"}}, "n",
                         model=model, artifacts=arts)


# -- flown_law: the law recovered from a closed-loop log, flown ---------------------------------
EXP1 = M100 / "T_MinNorma_UAV_DinInv_Real_exp1.mat"


def _flown_entry(path, **extra):
    return {"name": "flown", "type": "flown_law", "log": {"path": str(path), **extra}}


def _model_yaml(tmp_path):
    import yaml
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(VelocityModel(TRUE_PARAMS).to_dict()))
    return tmp_path / "model.yaml"


def _open_loop(ctrl, log):
    """The controller evaluated at the logged samples on the log's own states and desired
    trajectory (no simulation): what it would have sent where the flight was."""
    from quadsyn.sim.references import desired_reference
    ref = desired_reference(log)
    ctrl.reset()
    return np.array([ctrl(log.t[k], np.concatenate([log.eta[k], log.mu[k]]), ref)
                     for k in range(log.n)])


@pytest.mark.parametrize("log, match", [
    ({"path": "nope.csv"}, r"c\.log\.path: file .*nope\.csv does not exist"),
    ({"path": "f.csv", "colums": {}}, r"c\.log: unknown key 'colums' \(did you mean 'columns'"),
    ({"path": "f.csv", "time": "nominal"}, r"c\.log\.path: .*nominal"),
])
def test_flown_law_log_block_is_checked_at_load(tmp_path, log, match):
    from helpers import law_flight, write_law_csv

    from quadsyn.controllers.base import LoadContext
    from quadsyn.controllers.flown_law import FlownLawSpec
    from quadsyn.errors import RecipeError
    write_law_csv(tmp_path / "f.csv", law_flight(duration=8.0))
    with pytest.raises(RecipeError, match=match):
        FlownLawSpec.parse({"name": "flown", "type": "flown_law", "log": log}, "c",
                           LoadContext(base_dir=tmp_path))
    with pytest.raises(RecipeError, match=r"c\.period_s should be"):
        FlownLawSpec.parse({"name": "flown", "type": "flown_law", "log": {"path": "f.csv"},
                            "period_s": -1}, "c", LoadContext(base_dir=tmp_path))


def test_flown_law_synthesized_from_a_log_replays_its_commands(tmp_path):
    # a clean flight of a known law (sensor noise, no command noise): the recipe's flown_law
    # recovers it, the artifact states it, and the controller built from the artifact alone
    # sends the logged commands at the logged states
    import yaml
    from helpers import LAW_C, LAW_M, law_flight, run_cli, write_law_csv

    from quadsyn.artifacts import sha256
    from quadsyn.controllers import REGISTRY
    from quadsyn.logs.readers import read_log
    d = law_flight(command_noise=0.0, transient=False, duration=30.0)
    (tmp_path / "logs").mkdir()
    csv = write_law_csv(tmp_path / "logs" / "flight.csv", d)
    recipe = tmp_path / "r.yaml"
    recipe.write_text(yaml.safe_dump({"name": "flown", "model": str(_model_yaml(tmp_path)),
                                      "synthesize": {"controllers": [
                                          _flown_entry("logs/flight.csv")]}}))
    code, out, err = run_cli("synthesize", recipe, "--out", tmp_path / "s")
    assert code == 0, err
    art = yaml.safe_load((tmp_path / "s" / "flown.yaml").read_text())
    assert (art["type"], art["law"], art["delay_compensation"]) == \
        ("flown_law", "dynamic_compensation", "none")
    assert (art["damping"], art["command_derivative"]) == ("commanded", "backward_difference")
    np.testing.assert_allclose(art["law_model"]["M"], LAW_M, rtol=1e-3)
    np.testing.assert_allclose(art["law_model"]["C"], LAW_C, rtol=1e-3)
    assert art["period_s"] == pytest.approx(1 / 30, rel=1e-9)
    rec = art["recovery"]
    assert rec["log"] == {"path": "../logs/flight.csv", "sha256": sha256(csv)}
    assert rec["recovered"] and rec["threshold"] == 0.05 and "5 %" in rec["rule"]
    assert art["certificate"]["passed"] and "model_source" in art
    assert art["certificate"]["checks"]["compensation_recovered"]["margin"] > 0.04
    ctrl = REGISTRY["flown_law"].build(art)
    assert isinstance(ctrl, DynamicCompensationController) and ctrl.law_model is not None
    log = read_log(csv)
    U = _open_loop(ctrl, log)
    assert np.abs(U).max() > 1.0
    assert np.abs(U - log.mu_ref).max(axis=0).max() < 1e-3
    # quadsyn recover-law prints the same recovery and writes nothing
    code, out, err = run_cli("recover-law", recipe, cwd=tmp_path)
    assert code == 0, err
    assert "dynamic_compensation law, recovered" in out and "damping commanded" in out


def test_flown_law_refuses_a_log_that_follows_no_law(tmp_path):
    import yaml
    from helpers import law_flight, run_cli, write_law_csv
    d = law_flight(duration=20.0)
    d["mu_ref"] = np.random.default_rng(3).uniform(-1, 1, d["mu_ref"].shape)
    write_law_csv(tmp_path / "random.csv", d)
    recipe = tmp_path / "r.yaml"
    recipe.write_text(yaml.safe_dump({"name": "flown", "model": str(_model_yaml(tmp_path)),
                                      "synthesize": {"controllers": [
                                          _flown_entry("random.csv")]}}))
    code, out, err = run_cli("synthesize", recipe, "--out", tmp_path / "s")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "synthesize.controllers[0].log: the compensation law is not recovered from " \
           "random.csv: on axis" in err and "above the threshold of 5 %" in err
    assert not (tmp_path / "s").exists()
    code, out, err = run_cli("recover-law", recipe)
    assert code == 2 and "NOT recovered" in out and "not recovered from random.csv" in err


def test_flown_law_of_a_pure_kinematic_flight_builds_the_kinematic_controller(tmp_path):
    from helpers import law_flight, write_law_csv

    from quadsyn.controllers import REGISTRY
    from quadsyn.controllers.base import synthesize_entry
    write_law_csv(tmp_path / "k.csv", law_flight(kind="kinematic", duration=20.0))
    art = synthesize_entry(_flown_entry("k.csv"), "c", model=VelocityModel(TRUE_PARAMS),
                           base_dir=tmp_path, folder=tmp_path / "s")
    assert art["law"] == "kinematic" and "K3" not in art
    assert "pure kinematic" in art["recovery"]["compensation"]["skipped"]
    assert isinstance(REGISTRY["flown_law"].build(art), KinematicController)


@pytest.mark.skipif(not EXP1.is_file(), reason="real M100 logs not found in ../shared/data")
def test_flown_law_of_the_real_m100_flight_replays_its_commands(tmp_path):
    # open-loop evaluation at the logged samples on the log's own states: the recovered law
    # gives the logged vref within 1e-3 on every axis (in fact within the file's single
    # precision)
    import warnings

    from quadsyn.controllers import REGISTRY
    from quadsyn.controllers.base import synthesize_entry
    from quadsyn.controllers.flown_law import FlownLogSpec
    axes = ("u_l", "u_m", "u_n", "omega")
    pose = ("x", "y", "z", "psi")
    variables = {"dt": "dt", "t": "t", **{c: f"h[{i}]" for i, c in enumerate(pose)},
                 **{c: f"v[{i}]" for i, c in enumerate(axes)},
                 **{f"{c}_ref": f"vref[{i}]" for i, c in enumerate(axes)},
                 **{f"{c}_c": f"vc[{i}]" for i, c in enumerate(axes)},
                 **{f"{c}_d": f"hd[{i}]" for i, c in enumerate(pose)},
                 **{f"{c}_d_dot": f"hd_p[{i}]" for i, c in enumerate(pose)}}
    block = {"path": str(EXP1), "time": "nominal", "variables": variables}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                  # h and v are one sample longer
        art = synthesize_entry({"name": "flown", "type": "flown_law", "log": block}, "c",
                               model=VelocityModel(TRUE_PARAMS), folder=tmp_path)
        log = FlownLogSpec.parse(block, "l").log()
    np.testing.assert_allclose(art["K1"], 1.0, rtol=1e-4)
    np.testing.assert_allclose(art["K2"], 1.0, rtol=1e-4)
    # M_F, C_F are the flight computer's model rounded to 3 digits
    np.testing.assert_allclose(art["law_model"]["M"], M_F, atol=5e-4)
    np.testing.assert_allclose(art["law_model"]["C"], C_F, atol=5e-4)
    ctrl = REGISTRY["flown_law"].build(art)
    err = np.abs(_open_loop(ctrl, log) - log.mu_ref).max(axis=0)
    assert np.all(err < 1e-3), err
    assert err.max() < 1e-5                              # float32 vc, vref in the file
