import numpy as np
import pytest

from quadsyn.controllers.lyapunov_nmpc_controller import LyapunovNMPC, feedforward
from quadsyn.controllers.nmpc_ocp import OcpSpec, simulate_ocp_model
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import Lissajous
from quadsyn.sim.rk4 import DelayedHold, rk4_step
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

MODEL = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
TABLE2 = Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0])
AUX = dict(auxiliary="dyn", gamma=np.ones(4), rho=0.0, K1=np.ones(4),
           K2=np.array([2.0, 2, 2, 10]), K3=np.ones(4), K4=np.ones(4))
BASE = dict(horizon_s=1.0, steps=20, Q=[2, 2, 2, 10], R=[0.1] * 4,
            u_min=[-3.5, -3.5, -3, -11.5], u_max=[3.5, 3.5, 3, 11.5], du_max=[0.5, 0.5, 0.5, 2])


def nmpc(**kw):
    args = {**BASE, "lyapunov": AUX, **kw}
    return LyapunovNMPC("nmpc", MODEL, **args)


def test_ocp_prediction_matches_the_simulator():
    spec = OcpSpec(20, 0.05, (1,) * 4, (1,) * 4, (1,) * 4)
    nh = spec.n_hist(MODEL.delay_s)
    rng = np.random.default_rng(1)
    hist, U = rng.uniform(-1, 1, (nh, 4)), rng.uniform(-1, 1, (20, 4))
    x0 = np.array([0, 0, 1, 0.3, 0.2, 0.1, 0, 0.5])
    X = simulate_ocp_model(MODEL, spec, x0, hist, U)
    # the simulator's delayed hold of the same commands, integrated finely
    times = np.concatenate([-(np.arange(nh)[::-1] + 1) * 0.05, np.arange(20) * 0.05])
    hold = DelayedHold(times, np.vstack([hist[::-1], U]), MODEL.delay_s)
    x = x0.copy()
    for k in range(20):
        for a, b, u in hold.pieces(k * 0.05, (k + 1) * 0.05):
            for _ in range(10):
                x = rk4_step(MODEL.f, x, u, (b - a) / 10)
        np.testing.assert_allclose(X[k + 1], x, atol=1e-5)   # one RK4 step per piece


def test_feedforward_is_the_inverse_model_on_a_straight_line():
    # x_d = 2 t at psi_d = 0: mu_ff = (2, 0, 0, 0), constant -> u_ff = C mu_ff = p9 * 2
    p = np.array([[2.0, 0, 0, 0]])
    u = feedforward(MODEL, p, np.array([[2.0, 0, 0, 0]]), np.zeros((1, 4)))
    np.testing.assert_allclose(u, [[TRUE_PARAMS[8] * 2, 0, 0, 0]])


@pytest.fixture(scope="module")
def table2_run():
    ctrl = nmpc()
    return ctrl, simulate(MODEL, ctrl, TABLE2, np.array([0, 0, 1, 0, 0, 0, 0, 0.0]), 20.0, 0.01)


def test_bounds_and_rate_limits_hold_at_every_step(table2_run):
    ctrl, r = table2_run
    U = r.control_u
    assert np.all(U >= np.array(BASE["u_min"]) - 1e-9)
    assert np.all(U <= np.array(BASE["u_max"]) + 1e-9)
    du = np.abs(np.diff(np.vstack([np.zeros(4), U]), axis=0))
    assert np.all(du <= np.array(BASE["du_max"]) + 1e-9)
    assert not any(d["fallback"] for d in r.diagnostics)
    # and it tracks: steady-state error on x and y below 2 cm
    e = np.abs(r.error[r.t >= 10])
    assert e[:, 0].max() < 0.02 and e[:, 1].max() < 0.02
    # the per-axis Lyapunov bounds bind on a share of the axes and steps, not on all
    active = sum(d["lyapunov_active_axes"] for d in r.diagnostics)
    assert 0 < active < 4 * len(r.diagnostics)


def test_lyapunov_constraint_rejects_the_unconstrained_choice():
    # an auxiliary loop that decreases V fast (K3 = K4 = 5) asks more than the unconstrained
    # NMPC does in this state: the half-space must move the first input
    aux = dict(AUX, K3=np.full(4, 5.0), K4=np.full(4, 5.0))
    t, x = 2.001, np.array([5.406, 3.348, 8.821, 0.051, 0.076, -1.427, -0.135, -0.154])
    u_free = nmpc(lyapunov=None, du_max=None)(t, x, TABLE2)
    con = nmpc(lyapunov=aux, du_max=None)
    a, b, _ = con._lyapunov(t, x, TABLE2)
    assert a @ u_free > b + 0.05                    # V would decrease slower than under u_aux
    u = con(t, x, TABLE2)
    assert a @ u <= b + 1e-6 and con.diagnostics["lyapunov_active"]
    assert not con.diagnostics["lyapunov_relaxed"]
    assert np.abs(u - u_free).max() > 1e-2


def test_fallback_to_the_saturated_auxiliary_on_solver_failure(monkeypatch):
    ctrl = nmpc()
    x = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    monkeypatch.setattr(ctrl._solver, "step", lambda w, *a, **k: (w, False))
    _, _, u_aux = ctrl._lyapunov(0.0, x, TABLE2)
    lo, hi = ctrl._box()
    u = ctrl(0.0, x, TABLE2)
    assert ctrl.diagnostics["fallback"] and ctrl.diagnostics["status"] == "failed"
    np.testing.assert_allclose(u, np.clip(u_aux, lo, hi))


def test_ipopt_and_fast_agree_on_a_cold_start():
    # the fast solver's cold start iterates to convergence: the first inputs must coincide
    x = np.array([0.2, 0.1, 1.0, 0.0, 0.1, 0.0, 0.2, 0.0])
    np.testing.assert_allclose(nmpc()(0.0, x, TABLE2), nmpc(solver="ipopt")(0.0, x, TABLE2),
                               atol=1e-3)


def test_u_ref_slice_finds_u_ref_in_the_packed_parameters():
    from quadsyn.controllers.nmpc_ocp import pack_params, u_ref_slice
    layout = {"nx": 8, "nu": 4, "N": 20, "n_hist": 6}
    u_ref = np.arange(80.0).reshape(20, 4) + 1000
    p = pack_params(np.zeros(8), np.zeros((6, 4)), np.zeros((21, 4)), u_ref, np.zeros(4))
    assert p.shape == (8 + 24 + 84 + 80 + 4,)
    np.testing.assert_array_equal(p[u_ref_slice(layout)].reshape(20, 4), u_ref)


PAPER_DELAY = VelocityModel(TRUE_PARAMS, [0.21, 0.21, 0.15, 0.08])


@pytest.mark.parametrize("per_period", [1, 2, 3])
def test_prediction_of_the_delayed_state_at_any_period(per_period):
    # the controller's state at t + tau_j (what its Lyapunov constraint and auxiliary input see)
    # and its OCP's prediction of the nodes, against fine integration of the commands it sent
    from helpers import PredictionRecorder, fine_delayed_states
    h = 0.05
    rec = PredictionRecorder(LyapunovNMPC("nmpc", PAPER_DELAY, **{**BASE, "lyapunov": AUX},
                                          period_s=per_period * h, time_budget_s=60.0))
    simulate(PAPER_DELAY, rec, TABLE2, np.array([0, 0, 1, 0, 0.5, -0.3, 0.2, 0.4]), 1.5, 0.01)
    tau = PAPER_DELAY.delay_s
    spec, nh = rec.ctrl.spec, rec.ctrl.layout["n_hist"]
    sent_t = np.array([c[0] for c in rec.calls])
    sent_u = np.array([c[4] for c in rec.calls])
    worst, mu, ocp = 0.0, 0.0, 0.0
    for k, (t, x, predicted, hist, _) in enumerate(rec.calls[1:], start=1):
        fine = fine_delayed_states(PAPER_DELAY, t, x, sent_t[:k], sent_u[:k], t + tau)
        worst = max(worst, np.abs(predicted - fine).max())
        mu = max(mu, np.abs(predicted - fine)[:, 4:].max())
        if k == 4:
            # the OCP's nodes with every future command equal to the last one sent
            X = simulate_ocp_model(PAPER_DELAY, spec, x, hist[:nh], np.tile(sent_u[k - 1], (20, 1)))
            nodes = fine_delayed_states(PAPER_DELAY, t, x, sent_t[:k], sent_u[:k],
                                        t + h * np.arange(1, 21))
            ocp = np.abs(X[1:] - nodes).max()
    # before the fix (history shifted once per period, read per OCP step): 0.324 m/s at 2 and
    # 0.419 m/s at 3 OCP steps per period, in both the prediction and the OCP's nodes
    msg = (f"{per_period} OCP steps per period: state off by {worst:.3g} (mu {mu:.3g}), "
           f"OCP {ocp:.3g}")
    assert worst < 1e-6, msg
    assert ocp < 1e-5, msg                                       # one RK4 step per piece


def _spec():
    return {"name": "nmpc", "type": "lyapunov_nmpc", **BASE}


@pytest.mark.parametrize("dx, dy, found", [(0.1, 0.0, "dx = 0.1"), (0.0, -0.05, "dy = -0.05"),
                                          (0.1, 0.2, "dx = 0.1, dy = 0.2")])
def test_synthesis_refuses_point_of_interest_offsets(dx, dy, found):
    from quadsyn.controllers.base import synthesize_entry
    from quadsyn.errors import RecipeError
    key = "synthesize.controllers[2]"
    model = VelocityModel(TRUE_PARAMS, TRUE_DELAY, dx=dx, dy=dy)   # a model file's offsets
    with pytest.raises(RecipeError) as exc:
        synthesize_entry(_spec(), key, model=model)
    assert str(exc.value) == (f"{key}: lyapunov_nmpc needs point-of-interest offsets 0 (it is "
                              f"built on the decoupled model) but the model has {found} (from "
                              "vehicle.dx, vehicle.dy or the model file's point_of_interest)")
    # the same entry on the decoupled model synthesizes
    assert synthesize_entry(_spec(), key, model=MODEL)["type"] == "lyapunov_nmpc"
    # offsets the recipe's vehicle states are refused when the recipe is loaded
    with pytest.raises(RecipeError) as exc:
        synthesize_entry(_spec(), key, model=MODEL, dx=dx, dy=dy)
    assert str(exc.value) == (f"{key}: lyapunov_nmpc needs point-of-interest offsets 0 (it is "
                              f"built on the decoupled model) but vehicle has {found}")


def test_synthesize_cli_refuses_offsets_before_writing(tmp_path):
    import yaml
    from helpers import run_cli
    model = tmp_path / "model.yaml"
    model.write_text(yaml.safe_dump(VelocityModel(TRUE_PARAMS, TRUE_DELAY, dx=0.1).to_dict()))
    recipe = tmp_path / "r.yaml"
    recipe.write_text(yaml.safe_dump({"name": "poi", "vehicle": {"dx": 0.1, "dy": 0.0},
                                      "model": "model.yaml", "synthesize": {"controllers": [
                                          {"name": "kin", "type": "kinematic", "K1": [1] * 4,
                                           "K2": [2] * 4}, _spec()]}}))
    code, _, err = run_cli("synthesize", recipe, "--out", tmp_path / "syn")
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "synthesize.controllers[1]: lyapunov_nmpc needs " \
        "point-of-interest offsets 0" in lines[0] and "vehicle has dx = 0.1" in lines[0]
    assert not (tmp_path / "syn").exists()


def test_a_slow_clock_changes_nothing_unless_the_deadline_is_realtime(monkeypatch):
    """Every reading of the clock 1 s after the last (a machine far busier than any): with the
    default iteration budget the trajectory is identical to the one on a normal clock; with
    ``deadline: realtime`` every solve is late and the saturated auxiliary input is applied."""
    x0 = np.array([0.3, -0.2, 1, 0.1, 0, 0, 0, 0.0])
    normal = simulate(MODEL, nmpc(), TABLE2, x0, 2.0, 0.01)
    import quadsyn.controllers.lyapunov_nmpc_controller as ln
    clock = iter(range(10 ** 9))
    monkeypatch.setattr(ln.time, "perf_counter", lambda: float(next(clock)))
    slow = simulate(MODEL, nmpc(), TABLE2, x0, 2.0, 0.01)
    np.testing.assert_array_equal(slow.X, normal.X)
    np.testing.assert_array_equal(slow.control_u, normal.control_u)
    assert all(d["solve_time_s"] >= 1.0 and not d["late"] for d in slow.diagnostics)
    rt = nmpc(deadline="realtime", time_budget_s=0.05)
    late = simulate(MODEL, rt, TABLE2, x0, 2.0, 0.01)
    assert all(d["late"] and d["fallback"] for d in late.diagnostics)
    assert np.abs(late.X - normal.X).max() > 1e-3        # the deadline did change the flight
    with pytest.raises(ln.RecipeError, match="deadline should be iterations or realtime"):
        nmpc(deadline="soon")


def test_per_axis_lyapunov_decrease_holds_axis_by_axis_and_stops_the_chattering():
    """At every step the applied input makes each axis' share of V decrease at least as fast
    as the auxiliary input would (numpy laws, independent of the compiled step data), hence
    the sum too; on the Table 2 run the summed form reverses omega_ref several times a second
    and the per-axis form does not."""
    from quadsyn.evaluate.metrics import chattering
    ctrl = nmpc()
    x0 = np.array([0, 0, 1, 0, 0, 0, 0, 0.0])
    checked = []

    class Check:
        name, level, period = "c", "velocity", ctrl.period

        @property
        def diagnostics(self):
            return ctrl.diagnostics

        def reset(self):
            ctrl.reset()

        def __call__(self, t, x, ref):
            a, b, u_aux = ctrl._lyapunov(t, x, ref)
            lo, hi = ctrl._box()
            u = ctrl(t, x, ref)
            m, G = MODEL.M_diagonal, np.ones(4)
            mt = -a * m / G
            vdot_aux = -G * mt * np.tanh(mt)                    # K3 = K4 = I
            share = a * (u - u_aux)                             # V_dot_j(u) - V_dot_j(u_aux)
            assert np.all(vdot_aux <= 1e-12)
            if np.all(np.clip(u_aux, lo, hi) == u_aux):         # u_aux inside: no relaxation
                assert np.all(share <= 1e-6) and a @ u <= b + 1e-6 * (1 + abs(b))
                checked.append(t)
            return u
    r = simulate(MODEL, Check(), TABLE2, x0, 8.0, 0.01)
    assert len(checked) > 0.5 * len(r.control_t)
    summed = simulate(MODEL, nmpc(lyapunov={**AUX, "form": "sum"}), TABLE2, x0, 8.0, 0.01)
    c_axis = chattering(r.control_t, r.control_u, r.input_names)["sign_changes_per_s"]
    c_sum = chattering(summed.control_t, summed.control_u,
                       summed.input_names)["sign_changes_per_s"]
    name = r.input_names[3]
    assert c_sum[name] > 1.0 and c_axis[name] < 0.5 * c_sum[name], (c_axis, c_sum)


def test_recipe_keys_deadline_and_lyapunov_form_reach_the_artifact_and_are_checked():
    from quadsyn.controllers.base import synthesize_entry
    from quadsyn.controllers.lyapunov_nmpc import build
    from quadsyn.errors import RecipeError
    dyn = {"type": "dynamic_compensation", "K1": [1] * 4, "K2": [2] * 4, "K3": [1] * 4,
           "K4": [1] * 4}
    kw = dict(model=MODEL, artifacts={"dyn": dyn})
    art = synthesize_entry({**_spec(), "lyapunov": {"auxiliary": "dyn"}}, "c", **kw)
    assert art["deadline"] == "iterations" and art["lyapunov"]["form"] == "per_axis"
    art = synthesize_entry({**_spec(), "deadline": "realtime", "time_budget_s": 0.02,
                            "lyapunov": {"auxiliary": "dyn", "form": "sum"}}, "c", **kw)
    ctrl = build(art)
    assert ctrl.deadline == "realtime" and ctrl.time_budget == 0.02 and ctrl.lyap_form == "sum"
    with pytest.raises(RecipeError, match=r"c\.deadline should be one of"):
        synthesize_entry({**_spec(), "deadline": "soon"}, "c", **kw)
    with pytest.raises(RecipeError, match=r"c\.lyapunov\.form should be one of"):
        synthesize_entry({**_spec(), "lyapunov": {"auxiliary": "dyn", "form": "max"}}, "c", **kw)


def test_an_axis_at_rest_on_its_reference_is_held_at_the_auxiliary_input():
    """At the Table 2 start psi = psi_ref = 0 and omega = 0, so mu_c_omega = psi_d_dot +
    K2 tanh(K1 * 0 / K2) = 0 and mu_tilde_omega = 0: V_dot_omega = 0 for every input, and the
    instantaneous decrease asks nothing of omega_ref. The OCP's optimum turns the body (the
    unconstrained NMPC's first omega_ref is about -0.68 rad/s); over the held period
    V_omega(T) = T^2 (omega_ref - u_aux_omega)^2 / (2 m^2) no higher than under
    u_aux_omega = m * (0 + K4 tanh(0)) + c * 0 = 0 leaves omega_ref = 0. The state then stays
    on psi_ref, so the NMPC holds psi = 0 exactly over the run, as both baselines do."""
    x0 = np.array([0, 0, 1, 0, 0, 0, 0, 0.0])
    free = nmpc(lyapunov=None)(0.0, x0, TABLE2)
    assert free[3] < -0.3
    ctrl = nmpc()
    assert ctrl(0.0, x0, TABLE2)[3] == 0.0
    assert ctrl.diagnostics["lyapunov_active_axes"] >= 1


def test_table2_run_holds_yaw_on_its_reference(table2_run):
    _, r = table2_run
    assert np.all(r.control_u[:, 3] == 0.0)
    assert np.abs(r.X[:, 3]).max() == 0.0 and np.abs(r.error[:, 3]).max() == 0.0


@pytest.mark.parametrize("rho", [0.0, 0.4])
def test_axis_bounds_are_the_decrease_over_the_held_period(rho):
    """lo0, hi0 against a brute-force scan of the inputs that meet both conditions, computed
    from the state: over the hold, mu_tilde_j(T; u) = mu_tilde_j + T (mu_c_dot_j -
    (u - c_j mu_j) / m_j) and V_j(T; u) - V_j(0) <= (1 - rho) (V_j(T; u_aux) - V_j(0)); at the
    instant, V_dot_j(u) <= (1 - rho) V_dot_j(u_aux)."""
    from quadsyn.controllers.laws import lyapunov_halfspace
    ctrl = nmpc(lyapunov={**AUX, "rho": rho})
    m, c = MODEL.M_diagonal, MODEL.C_diagonal
    T = ctrl.period
    mu = np.array([0.5, -0.3, 0.2, 0.0])
    mu_c = np.array([0.8, -0.35, 0.2, 0.0])              # mu_tilde = (0.3, -0.05, 0, 0)
    dmu_c = np.array([0.1, -0.2, 0.3, 0.0])
    a, _, u_aux = lyapunov_halfspace(mu, mu_c, dmu_c, 1.0, 1.0, 1.0, rho, m, c)
    lo, hi = np.full(4, -10.0), np.full(4, 10.0)
    lo0, hi0, relaxed = ctrl._axis_bounds(a, u_aux, u_aux.copy(), lo, hi)
    assert not relaxed
    u = np.linspace(-4, 4, 800_001)                     # step 1e-5
    for j in range(2):                                  # the axes with mu_tilde_j != 0
        mt = mu_c[j] - mu[j]
        mt_T = mt + T * (dmu_c[j] - (u - c[j] * mu[j]) / m[j])
        mt_aux = mt + T * (dmu_c[j] - (u_aux[j] - c[j] * mu[j]) / m[j])
        hold = mt_T**2 - mt**2 <= (1 - rho) * (mt_aux**2 - mt**2)
        instant = mt * (dmu_c[j] - (u - c[j] * mu[j]) / m[j]) <= -(1 - rho) * mt * np.tanh(mt)
        ok = u[hold & instant]
        assert abs(lo0[j] - ok.min()) < 2e-5 and abs(hi0[j] - ok.max()) < 2e-5, (j, lo0, hi0)
        assert hi0[j] - lo0[j] > 1e-3                   # a genuine interval, not a point
    # mu_tilde_j = 0: held at u_aux_j = m_j mu_c_dot_j + c_j mu_j (eq. 29-30 with tanh(0) = 0)
    np.testing.assert_allclose(lo0[2:], m[2:] * dmu_c[2:] + c[2:] * mu[2:], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(lo0[2:], hi0[2:])
    # u_aux above the box on axis 0: the axis is relaxed to its saturated value
    hi_s = hi.copy()
    hi_s[0] = u_aux[0] - 0.5
    u_sat = np.minimum(u_aux, hi_s)
    lo0, hi0, relaxed = ctrl._axis_bounds(a, u_aux, u_sat, lo, hi_s)
    assert relaxed and lo0[0] == hi0[0] == hi_s[0]
