import numpy as np
import pytest

from quadsyn.sim.closed_loop import sample_times, simulate
from quadsyn.sim.references import Steps

HOLD = Steps([0.0], [[0.0, 0.0, 0.0, 0.0]])


class Integrator:
    """x' = u with one input and no delay; pose = (x, 0, 0, 0)."""

    state_names, input_names = ("x",), ("u",)
    delay_s = np.zeros(1)

    def f(self, x, u, d=None):
        return np.asarray(u, float) + (0.0 if d is None else d)

    def pose(self, X):
        X = np.atleast_2d(X)
        return np.column_stack([X[:, 0], np.zeros((len(X), 3))])


class Recorder:
    """Sends u = 1 and records the times and states it was called with."""

    name, level, period = "rec", "velocity", 1.0 / 30.0

    def __init__(self):
        self.calls, self.diagnostics = [], {}

    def reset(self):
        self.calls = []

    def __call__(self, t, x, ref):
        self.calls.append((t, float(x[0])))
        return np.array([1.0])


def test_the_controller_is_sampled_at_its_own_period_exactly():
    ctrl = Recorder()
    res = simulate(Integrator(), ctrl, HOLD, [0.0], 1.0, dt=0.01)
    times = np.array([c[0] for c in ctrl.calls])
    np.testing.assert_allclose(times, np.arange(30) / 30.0, atol=1e-15)
    # x' = 1 from x = 0: the state seen at t is t (the split steps integrate exactly)
    np.testing.assert_allclose([c[1] for c in ctrl.calls], times, atol=1e-12)
    assert res.X[-1, 0] == pytest.approx(1.0, abs=1e-12)


def test_jittered_instants_are_seeded_ordered_and_near_the_period():
    t = sample_times(0.02, 10.0, jitter=0.1, rng=np.random.default_rng(1))
    again = sample_times(0.02, 10.0, jitter=0.1, rng=np.random.default_rng(1))
    assert np.array_equal(t, again) and t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert np.diff(t).mean() == pytest.approx(0.02, rel=0.01)
    assert np.diff(t).std() == pytest.approx(0.002, rel=0.1)


def test_disturbances_reach_the_plant_and_the_sensor_sits_before_the_controller():
    ctrl = Recorder()
    n = 100
    d = np.full((n, 1), 0.5)                          # input disturbance: x' = 1 + 0.5
    res = simulate(Integrator(), ctrl, HOLD, [0.0], 1.0, dt=0.01,
                   input_disturbance=d)
    assert res.X[-1, 0] == pytest.approx(1.5, abs=1e-12)
    ctrl = Recorder()
    w = np.full((n, 1), -0.25)                        # wind-like input of f(x, u, d)
    res = simulate(Integrator(), ctrl, HOLD, [0.0], 1.0, dt=0.01, wind=w,
                   sensor=lambda y: y + 100.0)
    assert res.X[-1, 0] == pytest.approx(0.75, abs=1e-12)
    assert ctrl.calls[0][1] == 100.0                  # the controller saw the sensor's output
