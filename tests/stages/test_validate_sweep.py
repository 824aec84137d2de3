"""Sweeps through the validate stage: seeded draws reproducible run to run and identical on the
local and Dask backends, a crashing draw recorded with its seed, draws.csv and the sweep block;
a second-order model as the plant; simulate-log against an independent integration."""

import json

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers import SWEEP_DISTURBANCE as DISTURBANCE
from helpers import SWEEP_MODEL as MODEL
from helpers import run_cli

from quadsyn.models.velocity import VelocityModel
from quadsyn.recipe import load_recipe

RECIPE = """
name: tiny-sweep
model: model.yaml
synthesize:
  controllers:
    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}
validate:
  dt: 0.02
  sweep: {runs: 3, seed: 4}
  scenarios:
    - name: hover
      duration_s: 3
      reference: {type: setpoint, position: [1, 0, 1]}
      initial: {eta: [0, 0, 1, 0]}
      plant: {type: model, disturbance: identified, period_jitter: 0.05,
              mismatch: {drag: [0.8, 1.2]}}
      controllers: [kin]
"""


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    (d / "model.yaml").write_text(yaml.safe_dump({**MODEL.to_dict(),
                                                  "disturbance": DISTURBANCE}))
    (d / "r.yaml").write_text(RECIPE)
    code, _, err = run_cli("synthesize", d / "r.yaml", "--out", d / "synthesize")
    assert code == 0, err
    return d


def _validate(d, name, *args):
    code, _, err = run_cli("validate", d / "r.yaml", "--controllers", d / "synthesize",
                           "--out", d / name, *args)
    assert code == 0, err
    return json.loads((d / name / "metrics.json").read_text())


def test_local_and_dask_sweeps_are_identical_and_reproducible(tiny):
    a = _validate(tiny, "local", "--backend", "local")
    b = _validate(tiny, "dask", "--backend", "dask")
    sa = a["scenarios"]["hover"]["controllers"]["kin"]["sweep"]
    assert sa == b["scenarios"]["hover"]["controllers"]["kin"]["sweep"]
    assert sa["runs"] == 3 and sa["failed"] == 0 and sa["seed"] == 4
    da, db = (pd.read_csv(tiny / n / "draws.csv") for n in ("local", "dask"))
    pd.testing.assert_frame_equal(da, db)
    assert list(da.columns[:6]) == ["scenario", "controller", "draw", "seed", "ok", "error"]
    # the draws differ from each other (disturbance, jitter and drag factor are drawn) ...
    assert da["rmse_x"].nunique() == 3
    # ... and the sweep's p50 is the median of the draws it summarizes
    assert sa["steady_rmse"]["x"]["p50"] == pytest.approx(da["steady_rmse_x"].median(), rel=1e-5)
    # the nominal run is draw 0 of the sweep's seed
    assert a["scenarios"]["hover"]["controllers"]["kin"]["rmse"]["x"] == pytest.approx(
        da["rmse_x"][0], rel=1e-5)
    report = (tiny / "local" / "report.html").read_text()
    assert "Monte Carlo sweep" in report and "p5 / p50 / p95" in report


def test_a_crashing_draw_is_reported_with_its_seed(tiny, monkeypatch):
    from quadsyn.stages import fly as fly_mod
    from quadsyn.stages.validate import load_controllers, run_sweep
    real = fly_mod.fly

    def crash_on_one(flight, name, index=0, seed=0):
        if index == 1:
            raise FloatingPointError("draw 1 blew up")
        return real(flight, name, index, seed)
    monkeypatch.setattr(fly_mod, "fly", crash_on_one)
    recipe = load_recipe(tiny / "r.yaml")
    arts = load_controllers(recipe, tiny / "synthesize", None)
    table, summary = run_sweep(recipe, arts, 3, 9, "serial")
    assert summary["hover"]["kin"]["runs"] == 3 and summary["hover"]["kin"]["failed"] == 1
    bad = table[~table["ok"]]
    assert bad["draw"].tolist() == [1] and bad["seed"].tolist() == [9]
    assert "FloatingPointError: draw 1 blew up" in bad["error"].iloc[0]
    assert table["ok"].sum() == 2 and np.isfinite(table.loc[table["ok"], "rmse_x"]).all()


def test_a_second_order_model_is_a_plant(tmp_path):
    so = VelocityModel(MODEL.params, MODEL.delay_s, j2=np.array([0.02, 0.02, 0.03, 0.01]))
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(MODEL.to_dict()))
    (tmp_path / "so.yaml").write_text(yaml.safe_dump(so.to_dict()))
    text = RECIPE.replace("  sweep: {runs: 3, seed: 4}\n", "").replace(
        "plant: {type: model, disturbance: identified, period_jitter: 0.05,\n"
        "              mismatch: {drag: [0.8, 1.2]}}", "plant: {type: model, path: so.yaml}")
    (tmp_path / "r.yaml").write_text(text)
    code, _, err = run_cli("run", tmp_path / "r.yaml", "--out", tmp_path / "run")
    assert code == 0, err
    trace = pd.read_csv(tmp_path / "run" / "validate" / "traces" / "hover" / "kin.csv")
    so_states = [c for c in trace.columns if c not in ("t",)][:12]
    assert len(so.state_names) == 12 and set(so.state_names) <= set(trace.columns), so_states
    m = json.loads((tmp_path / "run" / "validate" / "metrics.json").read_text())
    assert not m["scenarios"]["hover"]["controllers"]["kin"]["diverged"]


def test_simulate_log_matches_an_independent_integration(tmp_path):
    from quadsyn.sim.rk4 import simulate_open_loop
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(MODEL.to_dict()))
    (tmp_path / "r.yaml").write_text(
        "name: sl\nsimulate_log:\n  out: flight.csv\n  plant: {type: model, path: model.yaml}\n"
        "  duration_s: 4\n  rate_hz: 30\n  jitter: 0.2\n  dt: 0.001\n"
        "  noise: {velocity_std_mps: 0, yaw_rate_std_rps: 0}\n  seed: 3\n")
    code, out, err = run_cli("simulate-log", tmp_path / "r.yaml")
    assert code == 0, err
    log = pd.read_csv(tmp_path / "flight.csv")
    t = log["t"].to_numpy()
    assert np.diff(t).max() > 1.1 / 30 and np.diff(t).min() < 0.9 / 30   # jittered instants
    u = log[["u_l_ref", "u_m_ref", "u_n_ref", "omega_ref"]].to_numpy()
    # the vehicle hovered (zero command) before the log's first command
    X = simulate_open_loop(MODEL.f, np.array([0, 0, 5, 0.3, 0, 0, 0, 0.0]), t, u, MODEL.delay_s,
                           substeps=20, history=(np.array([-1.0]), np.zeros((1, 4))))
    np.testing.assert_allclose(log[["x", "y", "z", "psi"]].to_numpy(), X[:, :4], atol=2e-5)
    np.testing.assert_allclose(log["vz"].to_numpy(), X[:, 6], atol=2e-5)


def test_simulate_log_never_replaces_a_file_without_force(tmp_path):
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(MODEL.to_dict()))
    (tmp_path / "r.yaml").write_text(
        "name: sl\nsimulate_log:\n  out: flight.csv\n  plant: {type: model, path: model.yaml}\n"
        "  duration_s: 1\n  rate_hz: 30\n  dt: 0.001\n  seed: 3\n")
    mine = tmp_path / "flight.csv"
    mine.write_text("a user's log\n")
    code, _, err = run_cli("simulate-log", tmp_path / "r.yaml")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "flight.csv: exists; simulate-log does not replace a file unless given --force" in err
    assert mine.read_text() == "a user's log\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flight.csv", "model.yaml", "r.yaml"]
    (tmp_path / "d").mkdir()
    code, _, err = run_cli("simulate-log", tmp_path / "r.yaml", "--out", tmp_path / "d",
                           "--force")
    assert code == 2 and "d: exists and is not a regular file" in err
    code, _, err = run_cli("simulate-log", tmp_path / "r.yaml", "--force")
    assert code == 0, err
    assert pd.read_csv(mine).shape[0] == 30                 # 1 s at 30 Hz replaced the file


def test_sweep_and_replay_keys_refused_at_load(tmp_path):
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(MODEL.to_dict()))
    cases = [
        (RECIPE.replace("sweep: {runs: 3, seed: 4}", "sweep: {runs: 0}"),
         r"validate.sweep.runs should be at least 1 but is 0"),
        (RECIPE.replace("initial: {eta: [0, 0, 1, 0]}", "initial: from_log"),
         r"initial: from_log needs a reference of type log"),
        (RECIPE.replace("controllers: [kin]\n", "controllers: [kin]\n      compare: flown\n"),
         r"compare: flown needs a reference of type log"),
    ]
    for text, pattern in cases:
        (tmp_path / "r.yaml").write_text(text)
        code, _, err = run_cli("check", tmp_path / "r.yaml")
        assert code == 2, err
        assert len(err.strip().splitlines()) == 1
        assert pytest.importorskip("re").search(pattern, err), err
    code, _, err = run_cli("validate", tmp_path / "r.yaml", "--backend", "spark")
    assert code == 2 and "--backend should be one of local, dask, serial" in err


def test_quiet_prints_no_sweep_bar_and_progress_counts_the_draws(tiny):
    # one progress path (quadsyn.progress): --quiet silences the sweep's count as the rest
    code, _, err = run_cli("--quiet", "validate", tiny / "r.yaml", "--controllers",
                           tiny / "synthesize", "--out", tiny / "quiet", "--runs", "2",
                           "--backend", "serial")
    assert code == 0, err
    assert "sweep" not in err and "2/2" not in err and "━" not in err, err
    code, _, err = run_cli("--progress", "validate", tiny / "r.yaml", "--controllers",
                           tiny / "synthesize", "--out", tiny / "shown", "--runs", "2",
                           "--backend", "serial")
    assert code == 0, err
    assert "sweep (serial): 2/2" in err, err


def test_failed_draws_exit_3_after_writing_a_report_that_shows_them_in_red(tiny, tmp_path):
    # a mass factor of up to 4e8 makes M of eq. 20 singular (condition number > 1e8): seed 0
    # flies draw 0 and fails draws 1-3 in check_invertible
    text = (tiny / "r.yaml").read_text().replace("mismatch: {drag: [0.8, 1.2]}",
                                                 "mismatch: {mass: [1, 4.0e+8]}")
    text = text.replace("seed: 4", "seed: 0")
    (tmp_path / "r.yaml").write_text(text.replace("model: model.yaml",
                                                  f"model: {tiny / 'model.yaml'}"))
    args = ("validate", tmp_path / "r.yaml", "--controllers", tiny / "synthesize", "--runs", "4",
            "--backend", "serial")
    code, out, err = run_cli(*args, "--out", tmp_path / "v")
    assert code == 3, err
    assert err.startswith(f"error: {tmp_path / 'v'}: 3 of 4 sweep draws failed (more than the "
                          "0 allowed by --allow-failed-draws); first: hover x kin draw 1 "
                          "(seed 0): ModelError: ")
    assert "singular" in err and out == "" and len(err.strip().splitlines()) == 1
    draws = pd.read_csv(tmp_path / "v" / "draws.csv")
    assert draws["ok"].tolist() == [True, False, False, False]
    page = (tmp_path / "v" / "report.html").read_text()
    assert "<p class='failtext'>3 of 4 sweep draws failed" in page
    assert "<h3 class='failtext'>Failed draws: 3 of 4</h3>" in page
    assert page.count("<tr class='fail'><td>kin</td>") >= 3
    code, out, err = run_cli(*args, "--out", tmp_path / "ok", "--allow-failed-draws", "3")
    assert code == 0 and "validate: wrote" in out, err
