import numpy as np
import pytest

from quadsyn.models.velocity_loop import InnerLoop, VelocityLoopPlant
from quadsyn.sim.rk4 import rk4_step


def _fly(plant, x, mu_ref, seconds, dt=0.005, wind=None):
    for _ in range(int(round(seconds / dt))):
        if wind is None:
            x = rk4_step(plant.f, x, mu_ref, dt)
        else:
            x = rk4_step(lambda s, u: plant.f(s, u, wind), x, mu_ref, dt)
    return x


def test_hover_is_an_equilibrium_at_any_heading():
    p = VelocityLoopPlant()
    for psi in (0.0, 1.0, -2.5):
        x = p.state_from(np.array([1.0, 2.0, 3.0, psi]), np.zeros(4))
        assert np.abs(p.f(x, np.zeros(4))).max() < 1e-12


@pytest.mark.parametrize("psi", [0.0, 0.8])
def test_commanded_body_velocity_and_yaw_rate_are_reached(psi):
    p = VelocityLoopPlant()
    x = p.state_from(np.array([0, 0, 5, psi]), np.zeros(4))
    cmd = np.array([1.2, -0.6, 0.4, 0.0])
    x = _fly(p, x, cmd, 30.0)
    np.testing.assert_allclose(p.observe(x)[4:], cmd, atol=2e-3)   # integral action
    x = _fly(p, p.state_from(np.array([0, 0, 5, psi]), np.zeros(4)), np.array([0, 0, 0, 0.5]),
             3.0)
    assert p.observe(x)[7] == pytest.approx(0.5, abs=1e-3)


def test_constant_wind_is_rejected_by_the_integrator_and_needs_tilt():
    p = VelocityLoopPlant()
    x = p.state_from(np.array([0, 0, 5, 0.0]), np.zeros(4))
    wind = np.array([4.0, 0.0, 0.0])
    x = _fly(p, x, np.zeros(4), 20.0, wind=wind)
    np.testing.assert_allclose(p.observe(x)[4:7], 0.0, atol=2e-3)
    # drag D w must be balanced by the thrust tilted against it: m g tan(theta) = -D_x w_x
    theta = x[4]
    assert -p.airframe.mass * p.airframe.g * np.tan(theta) == pytest.approx(
        p.loop.drag[0] * 4.0, rel=1e-3)


def test_tilt_limit_and_motor_limits_hold_on_an_aggressive_command():
    loop = InnerLoop(tilt_max=np.deg2rad(20.0), motor_tau=0.03)
    p = VelocityLoopPlant(loop=loop)
    x = p.state_from(np.array([0, 0, 5, 0.0]), np.zeros(4))
    worst_tilt, worst_u = 0.0, []
    for _ in range(400):
        cmd = p.motor_command(x, np.array([15.0, 0.0, 0.0, 0.0]))
        worst_u.append(cmd)
        x = rk4_step(p.f, x, np.array([15.0, 0.0, 0.0, 0.0]), 0.005)
        worst_tilt = max(worst_tilt, abs(x[4]))
    worst_u = np.array(worst_u)
    assert worst_u.min() >= p.airframe.u_min and worst_u.max() <= p.airframe.u_max
    assert np.rad2deg(worst_tilt) < 20.0 * 1.15            # PD overshoot on a saturated target
    assert len(p.state_names) == 19
