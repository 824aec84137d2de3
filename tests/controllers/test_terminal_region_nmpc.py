"""Synthesis, refusals and closed loops of the terminal-region and quasi-infinite-horizon NMPCs."""

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from quadsyn.controllers import terminal_region_nmpc as trn_mod
from quadsyn.controllers.base import REGISTRY, synthesize_entry
from quadsyn.errors import RecipeError, SynthesisError
from quadsyn.models.translational import G, TranslationalPlant
from quadsyn.sim.references import Steps

RECIPE = yaml.safe_load(
    (Path(__file__).parents[2] / "recipes" / "terminal_region.yaml").read_text())
TRN_SPEC, QIH_SPEC = RECIPE["synthesize"]["controllers"]
KEY = "synthesize.controllers[0]"
X, V = 0.066, 0.033
SLIDES_X0 = np.array([X, -X / 2, X / 2, V, -V, V])


def Setpoint(p=(0.0, 0.0, 0.0, 0.0)):
    """A constant pose (x, y, z, yaw) as the simulator's references give it."""
    return Steps([0.0], [list(p)])


@pytest.fixture(scope="module")
def trn_art():
    return synthesize_entry(copy.deepcopy(TRN_SPEC), KEY)


@pytest.fixture(scope="module")
def qih_art(trn_art):
    return synthesize_entry(copy.deepcopy(QIH_SPEC), "synthesize.controllers[1]",
                            artifacts={"trn": trn_art})


def _spec(**kw):
    s = copy.deepcopy(TRN_SPEC)
    s.update(kw)
    return s


def test_trn_artifact_holds_the_slides_numbers(trn_art):
    a = trn_art
    assert a["level"] == "thrust_attitude" and a["type"] == "terminal_region_nmpc"
    assert a["U"] == pytest.approx([1.0875] * 3, abs=5e-5)
    assert a["X_tilde"] == pytest.approx([0.0666] * 3, abs=5e-5)
    assert a["V_tilde"] == pytest.approx([0.033] * 3, abs=1e-12)
    Qs = np.array(a["Q_star"])
    assert Qs[np.ix_([0, 3], [0, 3])] == pytest.approx(np.array([[204, 399], [399, 834]]), abs=0.6)
    assert Qs[np.ix_([2, 5], [2, 5])] == pytest.approx(np.array([[202, 396], [396, 827]]), abs=0.6)
    assert np.array(a["K"]).shape == (3, 6) and np.array(a["P"]).shape == (6, 6)
    assert a["terminal_set_volume"] == pytest.approx((4 * X * V) ** 3)
    checks = a["certificate"]["checks"]
    gating = {k: c for k, c in checks.items() if c.get("gating", True)}
    assert all(c["passed"] for c in gating.values()) and a["certificate"]["passed"]
    assert checks["C2_returning_zoh"]["passed"] is False                  # reported, not claimed
    assert "continuous time" in a["certificate"]["guarantee"]
    assert a["thrust_cost"] == "vertical"                                 # the default
    yaml.safe_dump(a)                                                     # plain Python types only


def test_trn_auto_sizes(trn_art):
    a = synthesize_entry(_spec(X="auto", V="auto"), KEY)
    assert a["X"][0] * a["V"][0] > X * V
    assert a["terminal_set_volume"] > trn_art["terminal_set_volume"]


@pytest.mark.parametrize("kw, err, msg", [
    (dict(poles=[[-1, -0.5]] * 3), SynthesisError,
     r"synthesize.controllers\[0\].poles: axis x poles \(-1, -0.5\) are outside S_delta for "
     r"delta_s = 0.1 \(Lemma 2: lambda2/\(1-lambda1\) = 39.01 > "
     r"\(1-\|lambda4\|\)/\(-lambda3\) = 3.051\)"),
    (dict(U=[1.2, 1.2, 1.2]), SynthesisError,
     r"\.U: U = \[1.2, 1.2, 1.2\] is too large for eps_c = 10 deg \(Lemma 1"),
    (dict(U=[1.0, 1.0, 1.0], T_limit=10.5), SynthesisError,
     r"too large for T_limit = 10.5 \(Lemma 1"),
    (dict(V=[0.05, 0.033, 0.033]), SynthesisError,
     r"axis x X/V = 0.066/0.05 = 1.32 is outside the ratio interval \[1.965, 2.126\] for "
     r"delta_s = 0.1 \(Lemma 2"),
    (dict(X=[0.13] * 3, V=[0.065] * 3), SynthesisError,
     r"axis x K_p X_tilde \+ K_d V_tilde = .* > U = 1.088 \(Lemma 2\)"),
    (dict(X="auto"), RecipeError, r"X and V should both be 'auto'"),
    (dict(horizon_s=1.05), RecipeError,
     r"horizon_s = 1.05 should be a whole multiple of delta_s = 0.1"),
    (dict(Qx=1), RecipeError, r"unknown key 'Qx'"),
    (dict(poles=[[-16, -0.5]] * 2), RecipeError,
     r"poles has shape \(2, 2\) but should be \(3, 2\)"),
    (dict(T_limit=9.0), RecipeError, r"T_limit = 9 should exceed g"),
])
def test_trn_refused_recipes(kw, err, msg):
    with pytest.raises(err, match=msg):
        synthesize_entry(_spec(**kw), KEY)


def test_qih_artifact(qih_art, trn_art):
    a = qih_art
    P = np.array(a["P"])
    assert P[np.ix_([0, 3], [0, 3])] == pytest.approx(np.array([[65.08, 17.54], [17.54, 7.54]]),
                                                      abs=6e-3)
    assert P[np.ix_([2, 5], [2, 5])] == pytest.approx(np.array([[73, 21.5], [21.5, 11.5]]),
                                                      abs=1e-6)
    assert a["alpha"] == pytest.approx(a["alpha_input"])                 # input bounds bind
    assert a["alpha_lipschitz"] < a["alpha"]
    assert a["certificate"]["passed"] and all(
        c["passed"] for c in a["certificate"]["checks"].values())
    assert a["certificate"]["checks"]["C2_invariance_zoh"]["gating"] is False
    r = a["volume_ratios"]["trn"]["R_delta_over_Omega"]
    assert r == pytest.approx(trn_art["terminal_set_volume"] / a["terminal_set_volume"])
    yaml.safe_dump(a)


def test_qih_refusals_and_lqr():
    spec = copy.deepcopy(QIH_SPEC)
    spec["kappa"] = 2.5
    with pytest.raises(SynthesisError,
                       match=r"kappa = 2.5 is not below -max Re eig\(A_K\) = 2 \(Chen & Allgoewer"):
        synthesize_entry(spec, KEY)
    spec = copy.deepcopy(QIH_SPEC)
    spec["K"] = [[0, 0, -4]]
    with pytest.raises(RecipeError, match=r"\.K has shape \(1, 3\) but should be \(3, 6\)"):
        synthesize_entry(spec, KEY)
    spec = copy.deepcopy(QIH_SPEC)
    spec.update(K="lqr", alpha_condition="lipschitz")
    a = synthesize_entry(spec, KEY)
    assert a["alpha"] == pytest.approx(min(a["alpha_input"], a["alpha_lipschitz"]))


def _run(ctrl, x0, duration, dt=0.01):
    """Small local RK4 loop with zero-order hold at the controller period."""
    plant, ref = TranslationalPlant(), Setpoint()
    every = int(round(ctrl.period / dt))
    x, diags, xs = np.array(x0, float), [], []
    ctrl.reset()
    for k in range(int(round(duration / dt))):
        if k % every == 0:
            u = ctrl(k * dt, x, ref)
            assert np.all(u >= plant.u_min - 1e-9) and np.all(u <= plant.u_max + 1e-9)
            diags.append(dict(ctrl.diagnostics))
            xs.append(x.copy())
        k1 = plant.f(x, u)
        k2 = plant.f(x + dt / 2 * k1, u)
        k3 = plant.f(x + dt / 2 * k2, u)
        k4 = plant.f(x + dt * k3, u)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x, diags, np.array(xs)


@pytest.mark.parametrize("which", ["trn", "qih"])
@pytest.mark.parametrize("x0", [SLIDES_X0, np.array([0.4, -0.3, 0.3, 0, 0, 0])],
                         ids=["slides", "far"])
def test_closed_loop_converges_with_terminal_constraint_met(which, x0, trn_art, qih_art):
    art = trn_art if which == "trn" else qih_art
    ctrl = REGISTRY[art["type"]].build(art)
    assert ctrl.period == 0.1 and ctrl.level == "thrust_attitude"
    x, diags, xs = _run(ctrl, x0, 5.0)
    assert all(d["terminal_constraint_ok"] and d["applied"] == "plan" for d in diags)
    assert all(d["status"] in ("solved", "feasible") and not d["fallback"]
               and d["terminal_use"] <= 1 + 1e-6 for d in diags)
    assert np.abs(x).max() < 0.05 * np.abs(x0).max()
    assert diags[-1]["in_terminal_set"]


def test_fallbacks(trn_art):
    ctrl = trn_mod.TerminalSetNMPC(trn_art)
    # 3 m away the terminal box cannot be reached in 1 s with 10 deg of tilt: saturated local law
    x, diags, _ = _run(ctrl, [3.0, 0, 0, 0, 0, 0], 0.3)
    assert diags[0]["applied"] == "local_saturated" and not diags[0]["terminal_constraint_ok"]
    assert diags[0]["fallback"] and diags[0]["status"] == "failed"
    art = dict(trn_art, dual_mode=True)
    ctrl = trn_mod.TerminalSetNMPC(art)
    u = ctrl(0.0, SLIDES_X0 * 0.5, Setpoint())
    d = ctrl.diagnostics
    assert d["applied"] == "dual_mode" and d["status"] == "local" and not d["fallback"]
    assert d["solve_time_s"] == 0.0 and d["iterations"] == 0
    assert u == pytest.approx(ctrl.local(SLIDES_X0 * 0.5, np.zeros(3)))


def test_tracks_an_offset_setpoint(qih_art):
    ctrl = trn_mod.TerminalSetNMPC(qih_art)
    ref = Setpoint((1.0, -2.0, 1.5, 0.0))
    x = np.array([1.2, -2.1, 1.4, 0, 0, 0])
    u = ctrl(0.0, x, ref)
    assert ctrl.diagnostics["status"] in ("solved", "feasible")
    assert u[0] > G and u[2] < 0                              # climb, pitch back towards x_ref


def test_figures(trn_art, qih_art):
    from quadsyn.controllers.terminal_region_figures import ellipse_projection, figures
    P, alpha = np.array(qih_art["P"]), qih_art["alpha"]
    e = ellipse_projection(P, alpha, 0, 3, n=2000)
    # the projection's extent along x is the support function sqrt(alpha (P^-1)_xx)
    assert e[:, 0].max() == pytest.approx(np.sqrt(alpha * np.linalg.inv(P)[0, 0]), rel=1e-5)
    t = np.linspace(0, 1, 11)
    df = {"t": t, **{c: np.exp(-t) * 0.05 for c in ("x", "y", "z", "vx", "vy", "vz")},
          "T": np.full(11, G), "phi": np.zeros(11), "theta": np.zeros(11)}
    import pandas as pd
    figs = figures({"trn": trn_art, "qih": qih_art, "other": {"type": "kinematic"}},
                   {("s", "trn"): pd.DataFrame(df), ("s", "qih"): pd.DataFrame(df)})
    assert [n for n, _ in figs] == ["terminal_sets_qv"]
    assert len(figs[0][1].axes) == 6


FAR_MOVING = np.array([-0.3, 0.4, -0.4, 0.3, 0.0, -0.3])        # the far-moving scenario's start
WINDOW = (0.6, 1.1)


def _flown(ctrl, x0, duration, dt=0.01):
    """Control times, inputs (n, 3), states and diagnostics of :func:`_run`'s loop."""
    rec = []

    class Recorder:
        period = ctrl.period

        def reset(self):
            ctrl.reset()

        def __call__(self, t, x, ref):
            u = ctrl(t, x, ref)
            rec.append(np.array(u, float))
            return u

        @property
        def diagnostics(self):
            return ctrl.diagnostics

    _, diags, xs = _run(Recorder(), x0, duration, dt)
    return ctrl.period * np.arange(len(rec)), np.array(rec), xs, diags


def _reversals(U):
    """Per input, the k where du_k and du_{k-1} have opposite signs (both above 1e-6)."""
    du = np.diff(U, axis=0)
    big = np.abs(du) > 1e-6
    return ((du[1:] * du[:-1] < 0) & big[1:] & big[:-1]).sum(axis=0)


def test_no_tilt_chattering_while_the_terminal_box_is_active(trn_art):
    # issue 13: with the slides' thrust cost r_T (T - g)^2 the roll and pitch alternated by about
    # +-0.15 rad from one step to the next in 0.6-1.1 s of far-moving (4 reversals of the 5
    # steps, the most possible). The threshold comes from the response itself: the position
    # errors are monotone over the window, so a command that follows them reverses at most once.
    t, U, xs, diags = _flown(REGISTRY[trn_art["type"]].build(trn_art), FAR_MOVING, 1.2)
    win = (t >= WINDOW[0] - 1e-9) & (t <= WINDOW[1] + 1e-9)
    assert win.sum() == 6
    assert diags[int(np.flatnonzero(win)[0])]["terminal_use"] == pytest.approx(1.0, abs=1e-6)
    e = xs[win, :3]                                                       # set point at 0
    assert np.all(np.diff(np.abs(e), axis=0) < 0)                          # monotone errors
    rev = _reversals(U[win])
    assert rev[1] <= 1 and rev[2] <= 1, rev
    assert all(d["status"] == "solved" for d in diags)


def test_the_slides_thrust_cost_alternates_at_the_converged_optimum(trn_art):
    # the cause, not the solver: IPOPT converged on the slides' cost gives the alternation too,
    # with the tilt at its +-10 deg bound (the thrust-vector curvature is negative for T < T*,
    # tests/sets/test_terminal_region.py); the vertical-thrust cost on the same solver does not
    eps = np.radians(trn_art["eps_c_deg"])
    for cost, reversals in (("magnitude", 4), ("vertical", 0)):
        art = dict(trn_art, thrust_cost=cost)
        t, U, _, diags = _flown(trn_mod.TerminalSetNMPC(art, solver="ipopt"), FAR_MOVING, 1.2)
        win = (t >= WINDOW[0] - 1e-9) & (t <= WINDOW[1] + 1e-9)
        assert all(d["converged"] for d in diags), cost
        assert _reversals(U[win])[1:].tolist() == [reversals, reversals], cost
        at_bound = np.isclose(np.abs(U[win, 1:]), eps, atol=1e-6).any()
        assert at_bound == (cost == "magnitude"), cost


@pytest.mark.parametrize("x0", [[0.1, 0, 0, 0, 0, 0], [0, 0, 0, 0.5, 0, -0.5],
                                [0, 0, 0, 0.5, 0.5, -0.5]])
def test_gauss_newton_sqp_converges_from_cold_starts_to_the_ipopt_optimum(trn_art, x0):
    # symmetric starts give Hessian blocks with repeated eigenvalues, on which casadi's
    # eigen-clip convexification fails; the Gauss-Newton Hessian needs none
    ref = Setpoint()
    sqp = trn_mod.TerminalSetNMPC(trn_art, solver="sqp")
    u = sqp(0.0, np.array(x0, float), ref)
    d = sqp.diagnostics
    assert d["status"] == "solved" and d["iterations"] <= 10, d
    ipopt = trn_mod.TerminalSetNMPC(trn_art, solver="ipopt")
    u_ref = ipopt(0.0, np.array(x0, float), ref)
    assert ipopt.diagnostics["converged"]
    assert u == pytest.approx(u_ref, abs=1e-4)
