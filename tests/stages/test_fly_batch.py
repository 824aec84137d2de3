"""Batched sweep draws against the one-at-a-time path: the same traces and metrics to 1e-12
for the kinematic and dynamic-compensation laws on the rigid body behind its velocity loop with
wind and gusts, sensor noise through the Kalman filter, loop jitter and per-draw mismatch
(mass, drag, delays); a failing draw inside a batch; scenarios that fall back to one at a
time; the same draws table serial and on a local pool."""

import dataclasses

import numpy as np
import pytest
import yaml
from helpers import SWEEP_MODEL as MODEL
from helpers import run_cli

from quadsyn.recipe import load_recipe

TOL = 1e-12

RECIPE = """
name: batch-sweep
model: model.yaml
synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
    - {name: dyn, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1],
       K4: [1, 1, 1, 1]}
    - {name: dynb, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1],
       K4: [1, 1, 1, 1], damping: commanded, command_derivative: backward_difference}
validate:
  dt: 0.01
  scenarios:
    - name: gusty
      duration_s: 4
      reference: {type: lissajous, x: [3, 0.16, 3], y: [3, 0.32, 0], z: [1.5, 0.2, 8]}
      initial: {eta: [2, 0, 1, 0]}
      plant:
        type: rigid_body
        interface: velocity
        wind: {mean_mps: [6], direction_deg: 30, height_m: 8}
        sensors: {position_std_m: 0.05, yaw_std_rad: 0.01, velocity_std_mps: 0.05,
                  estimator: kalman}
        period_jitter: 0.1
        latency_s: 0.01
        mismatch: {mass: [0.9, 1.1], drag: [0.8, 1.2], delay: [0.7, 1.3]}
      controllers: [kin, dyn, dynb]
    - name: lagged
      duration_s: 3
      reference: {type: setpoint, position: [1, 0, 1]}
      initial: {eta: [0, 0, 1, 0]}
      plant: {type: rigid_body, interface: velocity, inner_loop: {motor_tau: 0.02},
              period_jitter: 0.05}
      controllers: [kin]
    - name: model-plant
      duration_s: 3
      reference: {type: setpoint, position: [1, 0, 1]}
      initial: {eta: [0, 0, 1, 0]}
      plant: {type: model, period_jitter: 0.05}
      controllers: [dyn]
"""
TRACES = ("X", "U", "pose", "control_t", "control_u", "control_pose")


@pytest.fixture(scope="module")
def proj(tmp_path_factory):
    d = tmp_path_factory.mktemp("batch")
    (d / "model.yaml").write_text(yaml.safe_dump(MODEL.to_dict()))
    (d / "r.yaml").write_text(RECIPE)
    code, _, err = run_cli("synthesize", d / "r.yaml", "--out", d / "synthesize")
    assert code == 0, err
    from quadsyn.stages.fly import flights
    from quadsyn.stages.validate import load_controllers
    recipe = load_recipe(d / "r.yaml")
    arts = load_controllers(recipe, d / "synthesize", None)
    return recipe, arts, flights(recipe, arts)


def _same_record(a: dict, b: dict) -> None:
    assert a["ok"] and b["ok"], (a, b)
    for metric, axes in a["value"].items():
        for axis, v in axes.items():
            assert b["value"][metric][axis] == pytest.approx(v, rel=0, abs=TOL), (metric, axis)
    assert set(a["value"]) == set(b["value"])


@pytest.mark.parametrize("name", ["kin", "dyn", "dynb"])
def test_batched_draws_equal_the_one_at_a_time_ones(proj, name):
    from quadsyn.stages.fly import fly, sweep_record
    from quadsyn.stages.fly_batch import batched, fly_batch
    _, _, content = proj
    flight = content["gusty"]
    assert batched(flight, name)
    draws, seed = range(3), 5
    paths = [True, False] if name == "dyn" else [True]        # compiled and numpy plant step
    one = [fly(flight, name, i, seed) for i in draws]
    for native in paths:
        recs, res = fly_batch(flight, name, draws, seed, record="full", keep_results=True,
                              native=native)
        for i, (r1, m1, _) in zip(draws, one):
            for k in TRACES:
                a, b = getattr(r1, k), getattr(res[i], k)
                assert a.shape == b.shape, k
                np.testing.assert_allclose(b, a, rtol=0, atol=TOL, err_msg=k)
            _same_record({"ok": True, "value": sweep_record(flight, r1, m1)}, recs[i])
    # the draws differ from each other (wind, noise, jitter and mismatch are drawn per draw)
    assert len({round(float(r[0].X[-1, 9]), 9) for r in one}) == 3
    # the sweep's record of a pose-only batch is the full one's
    pose_only = fly_batch(flight, name, draws, seed)
    for a, b in zip(recs, pose_only):
        _same_record(a, b)


def test_a_failing_draw_in_a_batch_is_recorded_and_the_others_fly(proj, monkeypatch):
    from quadsyn.sim.sweep import _guarded
    from quadsyn.stages import fly as fly_mod
    from quadsyn.stages import fly_batch as fb
    _, _, content = proj
    flight = content["gusty"]
    ok_one = [_guarded(lambda t: fly_mod.fly_task(content, t), ("gusty", "dyn", i, 2))
              for i in (0, 2)]
    real_batch, real_one = fb.realize_batch, fly_mod.realize

    def gust_of_nan_in_draw_1(*args, **kw):          # the batch's draw 1 (of 0, 1, 2)
        out = real_batch(*args, **kw)
        out["wind"][1, 120:] = np.nan
        return out

    def gust_of_nan(*args, **kw):
        r = real_one(*args, **kw)
        r.wind[120:] = np.nan
        return r
    monkeypatch.setattr(fb, "realize_batch", gust_of_nan_in_draw_1)
    recs = fb.fly_batch(flight, "dyn", range(3), 2)
    monkeypatch.setattr(fly_mod, "realize", gust_of_nan)
    bad_one = _guarded(lambda t: fly_mod.fly_task(content, t), ("gusty", "dyn", 1, 2))
    assert not recs[1]["ok"] and recs[1] == bad_one
    assert recs[1]["error"] == "FloatingPointError: the closed loop diverged (non-finite state)"
    assert recs[1]["where"].startswith("fly.py:")
    _same_record(ok_one[0], recs[0])
    _same_record(ok_one[1], recs[2])


def test_scenarios_without_a_batched_form_fly_one_at_a_time_with_the_same_table(proj):
    from quadsyn.sim.sweep import _guarded
    from quadsyn.stages.fly import fly_task
    from quadsyn.stages.fly_batch import batched, fly_draws, sweep_batches
    from quadsyn.stages.validate import run_sweep, sweep_tasks
    recipe, arts, content = proj
    assert not batched(content["lagged"], "kin")         # motor lag: no batched plant
    assert not batched(content["model-plant"], "dyn")    # the identified model as plant
    tasks = sweep_batches(content, recipe, 3, 7)
    assert [t for t in tasks if t[0] == "gusty"] == [
        ("gusty", c, 0, 3, 7, True) for c in ("kin", "dyn", "dynb")]
    assert [t for t in tasks if t[0] != "gusty"] == [
        ("lagged", "kin", i, i + 1, 7, False) for i in range(3)] + [
        ("model-plant", "dyn", i, i + 1, 7, False) for i in range(3)]
    # a batch task of a scenario found unbatchable in the worker flies one at a time
    forced = fly_draws(content, ("lagged", "kin", 0, 2, 7, True))
    assert forced == [_guarded(lambda t: fly_task(content, t), ("lagged", "kin", i, 7))
                      for i in range(2)]
    # the real sweep path: one process against a local pool of two workers, and each row
    # against the one-at-a-time draw
    serial, _ = run_sweep(recipe, arts, 3, 7, "serial", content)
    local, _ = run_sweep(recipe, arts, 3, 7, "local", content)
    import pandas as pd
    pd.testing.assert_frame_equal(serial, local)
    assert serial["ok"].all() and len(serial) == 5 * 3
    rows = sweep_tasks(recipe, 3, 7)
    assert list(zip(serial["scenario"], serial["controller"], serial["draw"])) == [
        r[:3] for r in rows]
    for (scen, name, i, s), (_, row) in zip(rows, serial.iterrows()):
        one = _guarded(lambda t: fly_task(content, t), (scen, name, i, s))["value"]
        for axis, v in one["rmse"].items():
            assert row[f"rmse_{axis}"] == pytest.approx(v, rel=0, abs=TOL)


def test_batch_size_depends_on_the_scenario_only(proj):
    from quadsyn.stages.fly_batch import MAX_BATCH, batch_size
    _, _, content = proj
    flight = content["gusty"]
    assert batch_size(flight) == MAX_BATCH
    long = dataclasses.replace(flight, scenario=dataclasses.replace(flight.scenario,
                                                                    duration_s=3600.0))
    assert 1 <= batch_size(long) < MAX_BATCH


def test_a_worker_flying_batches_in_numpy_is_told_from_a_compiled_one():
    """The compiled and the numpy batched step agree only to rounding: the cluster check
    compares which one a machine uses (the scheduler's own is not compared: it flies nothing)."""
    from quadsyn.sim.batch_native import native_rk4
    from quadsyn.sim.cluster import BATCH_STEP, environment, mismatch
    env = environment()
    assert env[BATCH_STEP] == ("compiled" if native_rk4() is not None else "numpy")
    other = "numpy" if env[BATCH_STEP] == "compiled" else "compiled"
    assert mismatch(env, {**env, BATCH_STEP: other}, who="this client") == \
        f"batched plant step {other} where this client runs {env[BATCH_STEP]}"
