"""Lemmas 1-3, the quasi-infinite-horizon ellipsoid and the certificates, against the slides."""

import math

import numpy as np
import pytest

from quadsyn.errors import SynthesisError
from quadsyn.models.translational import u_b
from quadsyn.sets import certificate as ce
from quadsyn.sets import terminal_region as tr

G = 9.81
EPS = math.radians(10)
S = (-16.0, -0.5)
POLES = [S, S, S]
KEY = "synthesize.controllers[0]"
K_QM = np.array([[0, 0, -4, 0, 0, -4], [0, 4 / G, 0, 0, 4 / G, 0], [-4 / G, 0, 0, -4 / G, 0, 0]])


def test_lambdas_are_the_matrix_exponential():
    from scipy.linalg import expm
    kp, kd = tr.gains(S)
    assert (kp, kd) == (8.0, 16.5)
    for t in (0.0, 0.03, 0.1):
        l1, l2, l3, l4 = tr.lambdas(S, t)
        assert np.allclose([[l1, l2], [l3, l4]], expm(np.array([[0, 1], [-kp, -kd]]) * t))


def test_lemma1_auto_is_the_slides_U():
    U = tr.lemma1_auto(G, 2 * G, EPS)
    assert U == pytest.approx(1.0875, abs=5e-5)
    assert U == pytest.approx(G * math.tan(EPS) / (math.sqrt(2) + math.tan(EPS)))   # closed form
    m = tr.check_lemma1([U] * 3, G, 2 * G, EPS, KEY)
    assert m["tilt"] == pytest.approx(0.0, abs=1e-12) and m["thrust"] > 0
    # with a thrust limit barely above hover, the thrust condition binds: 2U^2 + (U+g)^2 = T^2
    U2 = tr.lemma1_auto(G, 1.05 * G, EPS)
    assert 2 * U2 ** 2 + (U2 + G) ** 2 == pytest.approx((1.05 * G) ** 2)


def test_lemma1_refuses_U_too_large():
    with pytest.raises(SynthesisError,
                       match=r"U\.?: U = \[1\.2, 1\.2, 1\.2\] is too large for eps_c = 10 deg "
                       r"\(Lemma 1: sqrt\(Ux\^2 \+ Uy\^2\) = 1\.697 > "
                       r"\(g - Uz\) tan\(eps_c\) = 1\.518\)"):
        tr.check_lemma1([1.2, 1.2, 1.2], G, 2 * G, EPS, KEY + ".U")
    with pytest.raises(SynthesisError,
                       match=r"too large for T_limit = 10\.3 \(Lemma 1: .* = 10\.83 > 10\.3\)"):
        tr.check_lemma1([0.5, 0.5, 1.0], G, 10.3, EPS, KEY + ".U")
    with pytest.raises(SynthesisError, match=r"U_z = 10 is not below g = 9\.81 \(Lemma 1\)"):
        tr.check_lemma1([0.1, 0.1, 10.0], G, 4 * G, EPS, KEY + ".U")


def test_lemma2_slides_example():
    lo, hi = tr.ratio_interval(S, 0.1)
    assert lo <= 2.0 <= hi and tr.in_S_delta(S, 0.1)
    Xt, Vt = tr.bounding_region(0.066, 0.033, S, 0.1)
    assert Xt == pytest.approx(0.0666, abs=5e-5)
    assert Vt == pytest.approx(0.033, abs=1e-12)
    assert (Xt, Vt) == pytest.approx(tr.bounding_region_dense(0.066, 0.033, S, 0.1), abs=1e-9)
    res = tr.check_lemma2(0.066, 0.033, S, 0.1, 1.0875, KEY, "x")
    assert res["v_max_on_B"] == pytest.approx(8 * Xt + 16.5 * Vt)


def test_lemma2_auto_is_admissible_and_largest():
    U = tr.lemma1_auto(G, 2 * G, EPS)
    X, V = tr.lemma2_auto(S, 0.1, U)
    res = tr.check_lemma2(X, V, S, 0.1, U, KEY, "x")
    assert res["margin"] == pytest.approx(0.0, abs=1e-9)               # U is used up
    assert X * V >= 0.066 * 0.033
    lo, hi = tr.ratio_interval(S, 0.1)
    for rho in np.linspace(lo, hi, 50):                         # no admissible pair is larger
        xt, vt = tr.bounding_region(rho, 1.0, S, 0.1)
        v = U / (8 * xt + 16.5 * vt)
        assert rho * v * v <= X * V * (1 + 1e-9)


def test_lemma2_refusals():
    with pytest.raises(SynthesisError,
                       match=r"axis x poles \(-1, -0\.5\) are outside S_delta for delta_s = 0\.1 "
                       r"\(Lemma 2: lambda2/\(1-lambda1\) = 39\.01 > "
                       r"\(1-\|lambda4\|\)/\(-lambda3\) = 3\.051\)"):
        tr.check_poles((-1.0, -0.5), 0.1, KEY + ".poles", "x")
    with pytest.raises(SynthesisError,
                       match=r"axis y poles \(-1, 0\.5\) should be real, distinct and negative"):
        tr.check_poles((-1.0, 0.5), 0.1, KEY + ".poles", "y")
    with pytest.raises(SynthesisError,
                       match=r"axis z X/V = 0\.066/0\.05 = 1\.32 is outside the ratio interval "
                       r"\[1\.965, 2\.126\] for delta_s = 0\.1 \(Lemma 2"):
        tr.check_lemma2(0.066, 0.05, S, 0.1, 1.0875, KEY, "z")
    with pytest.raises(SynthesisError,
                       match=r"K_p X_tilde \+ K_d V_tilde = 8\*0\.1312 \+ 16\.5\*0\.065 = 2\.122 > "
                       r"U = 1\.087 \(Lemma 2\)"):
        tr.check_lemma2(0.13, 0.065, S, 0.1, 1.0875, KEY, "x")


def test_lemma3_Q_star_and_P():
    K = tr.gain_matrix(POLES)
    U = tr.lemma1_auto(G, 2 * G, EPS)
    Qs, Gamma, P = tr.lemma3(K, 10 * np.eye(6), (1, 1, 1), U)
    for i in (0, 1):
        assert Qs[np.ix_([i, i + 3], [i, i + 3])] == pytest.approx(
            np.array([[204, 399], [399, 834]]), abs=0.6)
    assert Qs[np.ix_([2, 5], [2, 5])] == pytest.approx(np.array([[202, 396], [396, 827]]), abs=0.6)
    assert Gamma[2].tolist() == [0.0] * 6
    # the slides' P table belongs to Q = diag(10, 10, 10, 1, 1, 1)
    _, _, P1 = tr.lemma3(K, np.diag([10, 10, 10, 1, 1, 1.0]), (1, 1, 1), U)
    assert P1[0, 0] == pytest.approx(16.73, abs=5e-3)
    assert P1[0, 3] == pytest.approx(12.73, abs=5e-3)
    assert P1[3, 3] == pytest.approx(25.77, abs=5e-3)
    AK = tr.closed_loop_matrix(K)
    assert np.allclose(AK.T @ P + P @ AK + Qs, 0, atol=1e-9)


def test_qih_P_and_alpha():
    P = tr.qih_P(K_QM, 10 * np.eye(6), np.eye(3), 1.0)
    for i in (0, 1):
        assert P[np.ix_([i, i + 3], [i, i + 3])] == pytest.approx(
            np.array([[65.08, 17.54], [17.54, 7.54]]), abs=6e-3)
    assert P[np.ix_([2, 5], [2, 5])] == pytest.approx(np.array([[73, 21.5], [21.5, 11.5]]),
                                                      abs=1e-9)
    lo, hi = tr.input_deviation_bounds(G, 2 * G, EPS)
    a_u = tr.alpha_input(K_QM, P, lo, hi)
    # the roll/pitch rows bind: alpha = eps^2 / (k P^-1 k')
    k = K_QM[1]
    assert a_u == pytest.approx(EPS ** 2 / (k @ np.linalg.solve(P, k)))
    rem = tr.alpha_remainder(K_QM, P, 1.0, alpha_cap=a_u, n_dirs=300)
    assert rem["alpha"] == pytest.approx(a_u)                    # exact condition does not bind
    assert 0.005 < rem["alpha_lipschitz"] < 0.02                  # the sufficient one does


def test_volumes():
    assert tr.box_volume([1, 2]) == 8.0
    assert tr.ellipsoid_volume(np.eye(2), 4.0) == pytest.approx(math.pi * 4)
    assert tr.ellipsoid_volume(np.eye(6) * 4, 1.0) == pytest.approx(math.pi ** 3 / 6 / 64)


def _trn_ingredients(Q=None):
    Q = 10 * np.eye(6) if Q is None else Q
    K = tr.gain_matrix(POLES)
    U = tr.lemma1_auto(G, 2 * G, EPS)
    Qs, _, P = tr.lemma3(K, Q, (1, 1, 1), U)
    return K, Qs, P


def test_certificate_passes_on_the_slides_region():
    K, Qs, P = _trn_ingredients()
    cert = ce.certify_terminal_region(POLES, 0.1, [0.066] * 3, [0.033] * 3, K, P, 10 * np.eye(6),
                                      (1, 1, 1), Q_star=Qs, n_random=300)
    assert all(c["passed"] for c in cert.values() if c.get("gating", True)), cert
    # held constant over delta (ZOH) the local law does not return R_delta:
    # v(delta) = -0.8 X - 0.65 V
    assert cert["C2_returning_zoh"]["margin"] == pytest.approx(
        1 - (0.8 * 0.066 + 0.65 * 0.033) / 0.033, abs=1e-6)
    assert cert["C1_input_analytic"]["margin"] == pytest.approx(
        cert["C1_input_sampled"]["margin"], abs=1e-9)
    # returning margin = 1 - (lambda1 + lambda2 V/X) at delta, the vertex (X, V)
    l1, l2, _, _ = tr.lambdas(S, 0.1)
    assert cert["C2_returning"]["margin"] == pytest.approx(1 - (l1 + l2 / 2), abs=1e-8)


def test_certificate_catches_broken_regions():
    K, Qs, P = _trn_ingredients()
    Q, r = 10 * np.eye(6), (1, 1, 1)
    bad_ratio = ce.certify_terminal_region(POLES, 0.1, [0.066] * 3, [0.05] * 3, K, P, Q, r,
                                           Q_star=Qs, n_random=100)
    assert not bad_ratio["C2_returning"]["passed"] and bad_ratio["C2_returning"]["margin"] < 0
    too_big = ce.certify_terminal_region(POLES, 0.1, [0.66] * 3, [0.33] * 3, K, P, Q, r,
                                         Q_star=Qs, n_random=100)
    assert not too_big["C1_input_sampled"]["passed"] and not too_big["C1_input_analytic"]["passed"]
    bad_P = ce.certify_terminal_region(POLES, 0.1, [0.066] * 3, [0.033] * 3, K, 0.5 * P, Q, r,
                                       Q_star=Qs, n_random=100)
    assert not bad_P["C3_decrease"]["passed"]


def test_ellipsoid_certificate():
    P = tr.qih_P(K_QM, 10 * np.eye(6), np.eye(3), 1.0)
    lo, hi = tr.input_deviation_bounds(G, 2 * G, EPS)
    a_u = tr.alpha_input(K_QM, P, lo, hi)
    good = ce.certify_ellipsoid(K_QM, P, a_u, 1.0, 10 * np.eye(6), np.eye(3), n_random=500)
    assert all(c["passed"] for c in good.values()), good
    bad = ce.certify_ellipsoid(K_QM, P, 2 * a_u, 1.0, 10 * np.eye(6), np.eye(3), n_random=500)
    assert not bad["C1_input_analytic"]["passed"] and not bad["C1_input_sampled"]["passed"]


def _input_of_thrust(w):
    """(T, phi, theta) of thrust vectors w (rows), psi = 0: T = |w|, asin(-w_y/T), atan2(w_x, w_z)
    (the inverse of w = T (s_theta c_phi, -s_phi, c_theta c_phi))."""
    T = np.linalg.norm(w, axis=1)
    return np.column_stack([T, np.arcsin(-w[:, 1] / T), np.arctan2(w[:, 0], w[:, 2])])


@pytest.mark.parametrize("T", [9.0, 9.5, 9.7, 9.8, 10.5])
def test_stage_cost_curvature_in_thrust_vector_coordinates(T):
    # with w = R(u) T e3 the model is linear (xi_ddot = w - g e3); along w_x at w = (0, 0, T):
    # the magnitude cost r_T (|w| - g)^2 + r_theta (w_x/w_z)^2 has
    # d2l/dw_x^2 = 2 r_T (1 - g/T) + 2 r_theta/T^2, the vertical cost r_T (w_z - g)^2 + ... has
    # 2 r_theta/T^2 (hand derivatives)
    r, h = (1.0, 0.7, 1.3), 1e-3
    w = np.array([[-h, 0, T], [0, 0, T], [h, 0, T]])
    for cost, closed in (("magnitude", 2 * r[0] * (1 - G / T) + 2 * r[2] / T ** 2),
                         ("vertical", 2 * r[2] / T ** 2)):
        lv = tr.stage_cost(np.zeros((3, 6)), _input_of_thrust(w), np.eye(6), r, G, cost)
        assert (lv[0] - 2 * lv[1] + lv[2]) / h ** 2 == pytest.approx(closed, rel=1e-6, abs=1e-8)
    # the magnitude cost is concave across the thrust below T* (a root of T^2 - gT + r_theta/r_T)
    T_star = (G + math.sqrt(G ** 2 - 4 * r[2] / r[0])) / 2
    assert (2 * r[0] * (1 - G / T) + 2 * r[2] / T ** 2 < 0) == (T < T_star)


def test_vertical_thrust_cost_under_the_local_law_is_v_z_squared():
    # R(u_b(v)) T_b e3 = v + g e3, so T_b cos(phi_b) cos(theta_b) - g = v_z exactly
    rng = np.random.default_rng(3)
    v = rng.uniform(-1.0, 1.0, (50, 3))
    u = u_b(v, 0.0, G)
    r = np.array([1.0, 0.5, 2.0])
    lv = tr.stage_cost(np.zeros((50, 6)), u, np.eye(6), r, G, "vertical")
    expect = r[0] * v[:, 2] ** 2 + r[1] * np.tan(u[:, 1]) ** 2 + r[2] * np.tan(u[:, 2]) ** 2
    assert lv == pytest.approx(expect, rel=1e-12, abs=1e-14)
    lm = tr.stage_cost(np.zeros((50, 6)), u, np.eye(6), r, G, "magnitude")
    assert lm - lv == pytest.approx(r[0] * ((np.linalg.norm(v + [0, 0, G], axis=1) - G) ** 2
                                            - v[:, 2] ** 2), abs=1e-12)
