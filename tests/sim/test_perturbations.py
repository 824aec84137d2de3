"""The plant options of a draw: wind, sensors, latency, jitter, disturbance and mismatch reach
the plant with the statistics they claim."""

import numpy as np
import pytest

from quadsyn.errors import RecipeError
from quadsyn.models.velocity import VelocityModel, diagonal_params
from quadsyn.models.velocity_loop import AttitudeLoopPlant, InnerLoop, VelocityLoopPlant
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.perturbations import (
    SensorsSpec,
    WindSpec,
    disturbance_samples,
    parse_mismatch,
    realize,
    streams,
)
from quadsyn.sim.plants import (
    ModelPlantSpec,
    PlantSource,
    RigidBodyPlantSpec,
    parse_plant,
    scaled_model,
    stderr_draw,
    with_latency,
)
from quadsyn.sim.sweep import draw_seed


class Hold:
    """A controller that sends one constant command."""

    def __init__(self, u, period=0.05):
        self.u, self.period, self.diagnostics = np.asarray(u, float), period, {}

    def reset(self):
        pass

    def __call__(self, t, y, ref):
        return self.u


class Zero:
    def eval(self, t):
        z = np.zeros((np.size(t), 4))
        return (z, z, z) if np.ndim(t) else (z[0], z[0], z[0])


def test_wind_mean_and_gust_intensity():
    w = WindSpec.parse({"mean_mps": [6], "direction_deg": 90, "sigma_mps": [1.0, 0.5, 0.3]},
                       "wind")
    np.testing.assert_allclose(w.mean, [0.0, 6.0, 0.0], atol=1e-12)
    n, dt = 200_000, 0.01
    s = w.sample(n, dt, np.random.default_rng(3))
    # along-wind (world y here) sigma 1, across (world -x) 0.5, vertical 0.3; the gusts'
    # correlation length makes the sample mean converge slowly: tolerance 3 standard errors
    assert np.mean(s[:, 1]) == pytest.approx(6.0, abs=0.15)
    np.testing.assert_allclose(np.std(s, axis=0), [0.5, 1.0, 0.3], rtol=0.1)
    calm = WindSpec.parse({"mean_mps": [1, 2, 0], "turbulence": "none"}, "wind")
    np.testing.assert_array_equal(calm.sample(5, dt, np.random.default_rng(0)),
                                  np.tile([1.0, 2.0, 0.0], (5, 1)))


def test_wind_reaches_the_rigid_body_through_drag():
    # level hover thrust, no moments: v_x' = -D_x (v_x - w) / m, so v_x(t) = w (1 - e^{-D t/m})
    plant = AttitudeLoopPlant(loop=InnerLoop(drag=(0.25, 0.25, 0.35)))
    x0 = plant.state_from([0, 0, 5], [0, 0, 0])
    n = 200
    wind = np.tile([3.0, 0.0, 0.0], (n, 1))
    r = simulate(plant, Hold(plant.u_hover), Zero(), x0, 2.0, 0.01, wind=wind)
    m = plant.airframe.mass
    assert r.X[-1, 6] == pytest.approx(3.0 * (1 - np.exp(-0.25 * 2.0 / m)), rel=1e-6)
    assert abs(r.X[-1, 11] - 5.0) < 1e-9 and abs(r.X[-1, 7]) < 1e-12


def test_sensor_noise_levels_and_the_kalman_filter():
    rng = np.random.default_rng(1)
    noisy = SensorsSpec.parse({"position_std_m": 0.1, "yaw_std_rad": 0.02,
                               "velocity_std_mps": 0.05, "yaw_rate_std_rps": 0.01},
                              "sensors").make(0.05, rng)
    x = np.array([1.0, 2.0, 3.0, 0.5, 0.2, -0.1, 0.0, 0.1])
    Y = np.array([noisy(x) for _ in range(20000)]) - x
    np.testing.assert_allclose(Y.std(axis=0), [0.1] * 3 + [0.02] + [0.05] * 3 + [0.01],
                               rtol=0.03)
    kf = SensorsSpec.parse({"position_std_m": 0.1, "velocity_std_mps": 0.05,
                            "estimator": "kalman"}, "sensors").make(0.05, rng)
    kf.reset()
    E = np.array([kf(x) for _ in range(4000)])[1000:] - x
    assert E[:, 0].std() < 0.1 / 2        # the filter averages a hovering vehicle's noise


def test_latency_adds_to_every_input_delay():
    model = VelocityModel(diagonal_params([0.3] * 4, [1.0] * 4), np.array([0.1, 0.2, 0.1, 0.05]))
    late = with_latency(model, 0.07)
    np.testing.assert_allclose(late.delay_s, [0.17, 0.27, 0.17, 0.12])
    # the response to a step sent at t = 0 starts exactly at delay + latency
    r = simulate(late, Hold([1.0, 0, 0, 0]), Zero(), np.zeros(8), 0.4, 0.01)
    moved = r.t[np.flatnonzero(np.abs(r.X[:, 4]) > 0)[0]]
    assert moved == pytest.approx(0.18, abs=1e-9)     # first grid point after 0.17 s


def test_jittered_instants_have_the_stated_spread():
    spec = parse_plant({"type": "model", "period_jitter": 0.1}, "plant")
    rngs = streams(draw_seed("r", "s", 0, 0))
    real = realize(spec, rngs, 100_000, 0.01, 0.05, 1000.0)
    steps = np.diff(real.samples)
    assert steps.mean() == pytest.approx(0.05, rel=1e-3)
    assert steps.std() / 0.05 == pytest.approx(0.1, rel=0.05)


def test_identified_disturbance_block_statistics():
    block = {"sample_step_s": 0.04, "axes": {
        "u_l": {"sigma": 0.2, "tau_c_s": 0.5}, "u_m": {"sigma": 0.1, "tau_c_s": 1.0},
        "u_n": {"sigma": 0.3, "tau_c_s": None}, "omega": {"sigma": 0.05, "tau_c_s": 0.3}}}
    dt, n = 0.01, 400_000
    d = disturbance_samples(block, n, dt, np.random.default_rng(5))
    np.testing.assert_allclose(d.std(axis=0), [0.2, 0.1, 0.3, 0.05], rtol=0.05)
    lag = int(0.5 / dt)                     # autocorrelation e^{-1} at one correlation time
    rho = np.corrcoef(d[:-lag, 0], d[lag:, 0])[0, 1]
    assert rho == pytest.approx(np.exp(-1.0), abs=0.03)
    # the white axis is held per logged sample (4 integration steps), then independent
    assert np.all(d[0:4, 2] == d[0, 2]) and d[4, 2] != d[3, 2]
    assert abs(np.corrcoef(d[:-4:4, 2], d[4::4, 2])[0, 1]) < 0.02
    with pytest.raises(RecipeError, match="sigma"):
        disturbance_samples({"axes": {"u_l": {}}}, 10, dt, np.random.default_rng(0))


def test_mismatch_factors_reach_the_rigid_body_and_the_model():
    spec = RigidBodyPlantSpec.parse({"interface": "velocity",
                                     "mismatch": {"mass": 1.2, "drag": [2.0, 2.0]}}, "plant")
    factors = spec.mismatch.draw(np.random.default_rng(0))
    assert factors == {"mass": 1.2, "inertia": 1.0, "drag": 2.0, "delay": 1.0}
    plant = spec.make(PlantSource(), {**factors, "inertia": 0.5, "delay": 1.5})
    nominal = VelocityLoopPlant()
    assert plant.airframe.mass == pytest.approx(1.2 * nominal.airframe.mass)
    np.testing.assert_allclose(plant.airframe.inertia, 0.5 * np.asarray(nominal.airframe.inertia))
    np.testing.assert_allclose(plant.loop.drag, 2.0 * np.asarray(nominal.loop.drag))
    np.testing.assert_allclose(plant.delay_s, 1.5 * nominal.delay_s)
    drawn = parse_mismatch({"mass": [0.8, 1.2]}, "m").draw(np.random.default_rng(1))["mass"]
    assert drawn == pytest.approx(0.8 + 0.4 * np.random.default_rng(1).uniform())
    model = VelocityModel(diagonal_params([0.2, 0.3, 0.4, 0.5], [1.0, 1.1, 1.2, 1.3]),
                          np.full(4, 0.1))
    s = scaled_model(model, {"mass": 2.0, "inertia": 3.0, "drag": 0.5, "delay": 2.0})
    np.testing.assert_allclose(s.M_diagonal, [0.4, 0.6, 0.8, 1.5])
    np.testing.assert_allclose(s.C_diagonal, [0.5, 0.55, 0.6, 0.65])
    np.testing.assert_allclose(s.delay_s, 0.2)


def test_stderr_draws_have_the_identified_spread():
    model = VelocityModel(diagonal_params([0.2, 0.3, 0.4, 0.5], [1.0, 1.1, 1.2, 1.3]),
                          np.full(4, 0.1))
    doc = {"stderr": {"p1": 0.01, "p9": 0.02}, "stderr_delay_s": {"u_l": 0.005}}
    rng = np.random.default_rng(2)
    draws = [stderr_draw(model, doc, 2.0, rng, "plant") for _ in range(4000)]
    p1 = np.array([d.params[0] for d in draws])
    p9 = np.array([d.params[8] for d in draws])
    tau = np.array([d.delay_s[0] for d in draws])
    assert p1.std() == pytest.approx(0.02, rel=0.05) and p1.mean() == pytest.approx(0.2, abs=1e-3)
    assert p9.std() == pytest.approx(0.04, rel=0.05)
    assert tau.std() == pytest.approx(0.01, rel=0.05)
    assert all(d.params[2] == 0.3 and d.delay_s[1] == 0.1 for d in draws[:50])   # no stderr
    with pytest.raises(RecipeError, match="stderr"):
        stderr_draw(model, {}, 1.0, rng, "plant")


@pytest.mark.parametrize("value,message", [
    ({"type": "model", "wind": {"mean_mps": [3]}}, r"plant.wind: plant 'model' has no drag"),
    ({"type": "rigid_body", "sensors": {"position_std_m": 0.1}}, r"plant.sensors: sensor noise"),
    ({"type": "rigid_body", "interface": "velocity", "mismatch": {"from": "stderr"}},
     r"plant.mismatch: from: stderr needs an identified model"),
    ({"type": "rigid_body", "interface": "velocity", "wind": {"mean": 3}},
     r"plant.wind: unknown key 'mean' \(did you mean 'mean_mps'\?"),
    ({"type": "model", "mismatch": {"mass": [1.2, 0.8]}}, r"plant.mismatch.mass should be"),
    ({"type": "model", "mismatch": {"from": "stderr", "mass": 2}}, r"not both \('mass'\)"),
    ({"type": "model", "period_jitter": 0.5}, r"plant.period_jitter = 0.5 should be"),
    ({"type": "translational", "disturbance": "identified"}, r"plant.disturbance: the identif"),
    ({"type": "rigid_body", "interface": "thrust_attitude", "delay_s": [0.1, 0.1]},
     r"plant.delay_s has 2 values but should have 1 or 3"),
    ({"type": "rigid_body", "interface": "velocity", "thrust_bias": 0.1},
     r"input_bias and thrust_bias apply to interface motor"),
])
def test_plant_options_refused_at_parse_time(value, message):
    with pytest.raises(RecipeError, match=message):
        parse_plant(value, "plant")


def test_interfaces_give_their_levels_and_plants():
    for interface, level, n_in in (("velocity", "velocity", 4),
                                   ("thrust_attitude", "thrust_attitude", 3),
                                   ("motor", "motor", 4)):
        spec = parse_plant({"type": "rigid_body", "interface": interface}, "plant")
        plant = spec.make(PlantSource())
        assert spec.level == level and len(plant.input_names) == n_in
    assert parse_plant("rigid_body", "plant").level == "motor"     # the old meaning stays
    assert isinstance(parse_plant({"type": "model"}, "plant"), ModelPlantSpec)
    att = parse_plant({"type": "rigid_body", "interface": "thrust_attitude"}, "p").make(
        PlantSource())
    x = att.state_from([0, 0, 2], [0, 0, 0])
    np.testing.assert_allclose(att.f(x, att.u_hover), 0.0, atol=1e-9)     # hover is a trim
