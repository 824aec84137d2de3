import numpy as np
import pytest

from quadsyn.sim.disturbances import (
    discretize_noise,
    dryden,
    dryden_filters,
    gauss_markov,
    low_altitude_scales,
)


def _autocorr(x, lag):
    x = x - x.mean()
    return float(np.dot(x[:-lag], x[lag:]) / np.dot(x, x))


def test_gauss_markov_has_its_sigma_and_correlation_time():
    rng = np.random.default_rng(7)
    dt, tau = 0.01, np.array([0.2, 0.5])
    d = gauss_markov(400_000, dt, [0.3, 1.5], tau, rng)
    np.testing.assert_allclose(d.std(axis=0), [0.3, 1.5], rtol=0.03)
    for j in range(2):                             # r(tau) = exp(-1) for a first-order process
        assert _autocorr(d[:, j], int(round(tau[j] / dt))) == pytest.approx(np.exp(-1), abs=0.02)


def test_gauss_markov_is_reproducible_from_its_seed():
    a = gauss_markov(100, 0.01, 1.0, 0.3, np.random.default_rng(3))
    b = gauss_markov(100, 0.01, 1.0, 0.3, np.random.default_rng(3))
    assert np.array_equal(a, b)


def test_van_loan_matches_the_closed_form_of_a_first_order_filter():
    a, b, dt = -2.0, 3.0, 0.05
    Ad, Qd = discretize_noise(np.array([[a]]), np.array([[b]]), dt)
    assert Ad[0, 0] == pytest.approx(np.exp(a * dt))
    # Qd = b^2 (e^{2 a dt} - 1) / (2 a)
    assert Qd[0, 0] == pytest.approx(b ** 2 * (np.exp(2 * a * dt) - 1) / (2 * a))


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_dryden_filters_have_the_mil_spec_spectrum(axis):
    V, sigma, L = 6.0, np.array([1.0, 0.8, 0.5]), np.array([3.0, 2.0, 1.5])
    A, B, C = dryden_filters(V, sigma, L)[axis]
    w = np.logspace(-2, 2, 50)
    H = np.array([(C @ np.linalg.solve(1j * wi * np.eye(len(A)) - A, B))[0, 0] for wi in w])
    T = L[axis] / V
    if axis == 0:      # MIL-F-8785C: Phi_u = sigma^2 2L/(pi V) / (1 + (L w / V)^2)
        phi = sigma[0] ** 2 * 2 * L[0] / (np.pi * V) / (1 + (T * w) ** 2)
    else:              # Phi_v = sigma^2 L/(pi V) (1 + 3 (L w / V)^2) / (1 + (L w / V)^2)^2
        phi = sigma[axis] ** 2 * L[axis] / (np.pi * V) * (1 + 3 * (T * w) ** 2) / \
            (1 + (T * w) ** 2) ** 2
    np.testing.assert_allclose(np.abs(H) ** 2 / np.pi, phi, rtol=1e-9)


def test_dryden_samples_have_the_stated_variance_and_heading():
    rng = np.random.default_rng(11)
    sigma, L = np.array([1.0, 0.6, 0.4]), np.array([0.6, 0.5, 0.3])
    g = dryden(120_000, 0.01, 6.0, sigma, L, rng)
    np.testing.assert_allclose(g.std(axis=0), sigma, rtol=0.04)
    turned = dryden(120_000, 0.01, 6.0, sigma, L, np.random.default_rng(11), heading=np.pi / 2)
    np.testing.assert_allclose(turned[:, 1], g[:, 0], atol=1e-12)   # along-wind now on +y


def test_low_altitude_scales_at_the_reference_height():
    sigma, L = low_altitude_scales(6.096, 10.0)     # 20 ft
    d = 0.177 + 0.000823 * 20.0
    assert L[2] == pytest.approx(6.096)
    assert L[0] == pytest.approx(20.0 / d ** 1.2 * 0.3048)
    assert sigma[2] == pytest.approx(1.0) and sigma[0] == pytest.approx(1.0 / d ** 0.4)
