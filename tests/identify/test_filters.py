import numpy as np
import pytest
import scipy.signal as sg

from quadsyn.identify.filters import delayed_hold, filter_foh, filter_zoh, recurrence


@pytest.fixture
def signal():
    t = np.linspace(0.0, 20.0, 2001)
    return t, np.sin(t) + 0.3 * np.sign(np.sin(3 * t))


@pytest.mark.parametrize("lam", [0.3, 1.0, 7.0])
def test_foh_filter_matches_lsim(signal, lam):
    t, u = signal
    _, y, _ = sg.lsim(([lam], [1, lam]), u, t)            # lsim interpolates linearly
    np.testing.assert_allclose(filter_foh(t, u, lam), y, atol=1e-12)


def test_zoh_filter_matches_lsim_without_interpolation(signal):
    t, u = signal
    _, y, _ = sg.lsim(([2.0], [1, 2.0]), u, t, interp=False)
    np.testing.assert_allclose(filter_zoh(t, u, 2.0), y, atol=1e-12)


def test_zoh_on_irregular_grid_is_exact_for_a_step():
    # a unit step sent at t = 0 on an irregular grid: y = 1 - e^{-a t} at every sample
    t = np.cumsum(np.r_[0.0, np.random.default_rng(1).uniform(0.01, 0.2, 300)])
    y = filter_zoh(t, np.ones_like(t), 1.7, y0=0.0)
    np.testing.assert_allclose(y, 1 - np.exp(-1.7 * t), atol=1e-12)


def test_delayed_step_switches_between_samples():
    # the step sent at t = 1.0 arrives at 1.0 + 0.123, inside a sample interval
    t = np.arange(0.0, 5.0, 0.1)
    u = (t >= 1.0).astype(float)
    y = filter_zoh(t, u, 2.0, delay=0.123, u_before=0.0)
    expect = np.where(t > 1.123, 1 - np.exp(-2.0 * (t - 1.123)), 0.0)
    np.testing.assert_allclose(y, expect, atol=1e-12)


def test_recurrence_is_stable_over_long_signals():
    # 10 000 s at lambda = 1 would overflow e^{lambda t} without blocks
    t = np.linspace(0, 10000, 100001)
    y = filter_zoh(t, np.ones_like(t), 1.0)
    assert np.all(np.isfinite(y))
    assert y[-1] == pytest.approx(1.0, abs=1e-12)


def test_recurrence_vector_input():
    decay = np.full(3, np.log(2.0))
    y = recurrence(decay, np.ones((3, 2)), np.array([8.0, 0.0]))
    # y1 = 8/2 + 1 = 5, y2 = 3.5, y3 = 2.75 ; second column 1, 1.5, 1.75
    np.testing.assert_allclose(y, [[8, 0], [5, 1], [3.5, 1.5], [2.75, 1.75]])


def test_delayed_hold_lookup():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    u = np.array([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(delayed_hold(t, u, 0.15), [1.0, 1.0, 1.0, 2.0])


def test_history_of_commands_in_flight_at_the_start():
    # a command sent at t = -0.1 arrives at 0.1 with delay 0.2; the log itself starts at 0
    t = np.arange(0.0, 2.0, 0.05)
    u = np.ones_like(t)
    y = filter_zoh(t, u, 1.0, y0=0.0, delay=0.2, u_before=0.0,
                   history=(np.array([-0.1]), np.array([1.0])))
    np.testing.assert_allclose(y, np.where(t > 0.1, 1 - np.exp(-(t - 0.1)), 0.0), atol=1e-12)
