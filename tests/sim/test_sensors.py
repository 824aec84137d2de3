import numpy as np
import pytest
from scipy.linalg import solve_discrete_are, solve_discrete_lyapunov

from quadsyn.sim.sensors import KalmanEstimator, NoisySensor, body_to_world, world_to_body


def test_body_and_world_frames_are_inverse_rotations():
    mu = np.array([1.0, 0.5, -0.2, 0.3])
    v = body_to_world(0.7, mu)
    assert v[0] == pytest.approx(np.cos(0.7) - 0.5 * np.sin(0.7))
    np.testing.assert_allclose(world_to_body(0.7, v), mu, atol=1e-15)


def test_sensor_noise_has_the_stated_standard_deviations():
    s = NoisySensor(0.05, 0.01, 0.1, np.random.default_rng(0), yaw_rate_std=0.02)
    Y = np.array([s(np.zeros(8)) for _ in range(40_000)])
    np.testing.assert_allclose(Y.std(axis=0), [0.05] * 3 + [0.01] + [0.1] * 3 + [0.02],
                               rtol=0.03)


def test_kalman_error_matches_the_steady_state_riccati_covariance():
    """On a constant-velocity flight the filtered position error has the variance predicted
    from the steady-state gain of the Riccati equation (a second computation of the filter)."""
    dt, sp, sv, sa = 0.02, 0.1, 0.2, 0.5
    est = KalmanEstimator(dt, sp, 0.01, sv, accel_std=sa)
    sensor = NoisySensor(sp, 0.01, sv, np.random.default_rng(5))
    n = 20_000
    v = np.array([1.0, -0.5, 0.2, 0.0])
    errs = []
    for k in range(n):
        truth = np.concatenate([v * k * dt, v])          # yaw stays 0: body = world
        e = est(sensor(truth))
        if k > 500:
            errs.append(e[:4] - truth[:4])
    errs = np.array(errs)
    F = np.array([[1.0, dt], [0.0, 1.0]])
    Q = sa ** 2 * np.array([[dt ** 4 / 4, dt ** 3 / 2], [dt ** 3 / 2, dt ** 2]])
    R = np.diag([sp ** 2, sv ** 2])
    P_prior = solve_discrete_are(F.T, np.eye(2), Q, R)  # the a-priori steady-state covariance
    K = P_prior @ np.linalg.inv(P_prior + R)
    # the truth has no acceleration: e+ = (I - K) F e + K r, so its covariance solves
    # S = (I - K) F S F' (I - K)' + K R K'
    A = (np.eye(2) - K) @ F
    S = solve_discrete_lyapunov(A, K @ R @ K.T)
    for j in range(3):
        assert errs[:, j].std() == pytest.approx(np.sqrt(S[0, 0]), rel=0.05)
        assert errs[:, j].std() < 0.6 * sp
