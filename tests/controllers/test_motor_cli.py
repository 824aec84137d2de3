"""The motor-level controllers through the command line: refusals with exit code 2 and one line,
and one quick end-to-end ``quadsyn run`` whose artifacts and metrics are checked."""

import copy
import json
import re

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers import run_cli

from quadsyn.controllers import linear_mpc as lm
from quadsyn.evaluate.metrics import run_metrics
from quadsyn.models import rigid_body as rb
from quadsyn.sets.invariant import invariance_margin_lp
from quadsyn.sets.polytope import Polytope
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.plants import initial_state
from quadsyn.sim.references import make_reference

NMPC = "    - {name: n, type: full_state_nmpc}\n"      # cheap to synthesize: shifts the index


def _recipe(*controllers):
    return "name: motor-bad\nsynthesize:\n  controllers:\n" + "".join(controllers)


BAD = [
    # constraints that leave no invariant terminal set (hover at z = 0 excluded)
    (_recipe(NMPC, "    - {name: l, type: linear_mpc, output_limits: {z: [0.5, 2.0]}}\n"),
     r"synthesize\.controllers\[1\]\.output_limits\.z = \[0\.5, 2\] leaves no invariant terminal "
     r"set: .*hover at z = 0"),
    (_recipe("    - {name: l, type: linear_mpc, horizon: 3}\n"),
     r"synthesize\.controllers\[0\]: unknown key 'horizon' \(expected one of: name, type, "),
    (_recipe("    - {name: l, type: linear_mpc, airframe: boeing747}\n"),
     r"synthesize\.controllers\[0\]\.airframe should be one of me425, crazyflie2, m100, "
     r"default but is 'boeing747'"),
    (_recipe("    - {name: l, type: linear_mpc, airframe: {base: me425, mass: 100}}\n"),
     r"synthesize\.controllers\[0\]\.airframe: airframe me425\+custom: hover needs u = 8\.758929 "
     r"per motor .*outside \[u_min, u_max\] = \[0, 1\.5\]"),
    (_recipe("    - {name: l, type: offset_free_mpc, airframe: {base: me425, wingspan: 1}}\n"),
     r"synthesize\.controllers\[0\]\.airframe: unknown key 'wingspan'"),
    (_recipe("    - {name: l, type: linear_mpc, max_iterations: 2}\n"),
     r"synthesize\.controllers\[0\]\.max_iterations = 2: for the terminal set of subsystem x, "
     r".*did not converge in 2 iterations"),
]


@pytest.mark.parametrize("text,pattern", BAD, ids=["no-invariant-set", "unknown-key",
                                                   "airframe-name", "airframe-cannot-hover",
                                                   "airframe-key", "iteration-cap"])
def test_bad_motor_recipes_exit_2_with_one_line(tmp_path, text, pattern):
    path = tmp_path / "r.yaml"
    path.write_text(text)
    code, _, err = run_cli("synthesize", path, "--out", tmp_path / "o")
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"error: {path}: ")
    assert re.search(pattern, lines[0]), lines[0]
    assert not (tmp_path / "o").exists()
    assert not list(tmp_path.glob(".*"))                  # no staged temporary folder either


QUICK = """\
name: motor-quick
synthesize:
  controllers:
    - {name: lmpc, type: linear_mpc, airframe: me425, Ts: 0.2, N: 20, angle_limit_deg: 2}
validate:
  dt: 0.01
  scenarios:
    - name: regulate
      duration_s: 8
      plant: rigid_body
      initial: {position: [2, 2, 2], yaw_deg: 45}
      reference: {type: setpoint, position: [0, 0, 0], yaw: 0}
      controllers: [lmpc]
"""


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("motor")
    recipe = folder / "quick.yaml"
    recipe.write_text(QUICK)
    code, out, err = run_cli("run", recipe, "--out", folder / "run")
    assert code == 0, err
    return folder / "run"


def test_regulation_metrics_from_2m_and_45deg(quick_run):
    m = json.loads((quick_run / "validate" / "metrics.json").read_text())
    r = m["scenarios"]["regulate"]["controllers"]["lmpc"]
    assert r["constraint_violations"] == 0
    assert r["solver_failures"] == 0 and not r["diverged"]
    assert r["settling_time_s"] is not None and r["settling_time_s"] <= 8.0
    # the trace, at every integration step: each subsystem back, bounds held throughout
    df = pd.read_csv(quick_run / "validate" / "traces" / "regulate" / "lmpc.csv")
    late = df[df["t"] >= 7.5]
    assert np.abs(late[["x", "y", "z"]].to_numpy()).max() < 0.1          # 5 % of 2 m
    assert np.abs(late["gamma"]).max() < 0.05 * np.pi / 4
    assert np.rad2deg(np.abs(df[["alpha", "beta"]].to_numpy())).max() <= 2.0
    U = df[["u1", "u2", "u3", "u4"]].to_numpy()
    assert U.min() >= rb.ME425.u_min and U.max() <= rb.ME425.u_max


def test_artifact_holds_every_subsystem_and_a_passed_certificate(quick_run):
    art = yaml.safe_load((quick_run / "synthesize" / "lmpc.yaml").read_text())
    assert art["type"] == "linear_mpc" and art["level"] == "motor"
    assert art["angle_limit_deg"] == 2.0
    for s, n in (("x", 4), ("y", 4), ("z", 2), ("yaw", 2)):
        sub = art["subsystems"][s]
        A, B, K, P = (np.asarray(sub[k], float) for k in ("A", "B", "K", "P"))
        assert A.shape == (n, n) and B.shape == (n, 1) and K.shape == (1, n)
        assert P.shape == (n, n) and np.allclose(P, P.T) and np.linalg.eigvalsh(P).min() > 0
        ts = sub["terminal_set"]
        H, h = np.asarray(ts["A"], float), np.asarray(ts["b"], float)
        assert H.shape == (ts["n_rows"], n) and h.shape == (ts["n_rows"],)
        assert ts["vertex_count"] >= n + 1 and ts["iterations"] >= 1
        # invariance of the stored H-representation, checked here again by LPs
        assert invariance_margin_lp(A + B @ K, Polytope(H, h)) >= -1e-9
        c = art["certificate"][s]
        assert c["invariance_lp"]["passed"] and c["admissible"]["passed"]
        assert c["invariance_sampling"]["passed"] and c["invariance_sampling"]["violations"] == 0
    cert = art["certificate"]
    assert cert["passed"] and cert["motor_limits"]["passed"]
    assert len(cert["checks"]) == 13 and all(c["passed"] for c in cert["checks"].values())


def test_report_shows_the_terminal_sets_and_certificates(quick_run):
    html = (quick_run / "validate" / "report.html").read_text()
    assert 'alt="lmpc: terminal sets" src="data:image/png;base64,' in html
    assert 'alt="regulate: commands with their bounds" src="data:image/png;base64,' in html
    assert "<td>x.invariance_lp</td>" in html and "<td>motor_limits</td>" in html


def test_constraint_violations_really_count_angles_and_motor_limits(quick_run):
    """The motor families state angle_limit_deg as bounds on the alpha/beta states (radians,
    the states' unit) beside the motor limits: a too-tight copy of either must show up."""
    art = yaml.safe_load((quick_run / "synthesize" / "lmpc.yaml").read_text())
    plant = rb.RigidBodyPlant(rb.ME425)
    ref = make_reference({"type": "setpoint", "position": [0, 0, 0], "yaw": 0}, "ref")
    x0 = initial_state("rigid_body", {"position": [2, 2, 2], "yaw_deg": 45}, "initial")
    res = simulate(plant, lm.build(art), ref, x0, 3.0, 0.01)
    assert run_metrics(res, art, plant, 1.0)["constraint_violations"] == 0
    tight = copy.deepcopy(art)
    tight["angle_limit_deg"] = 0.5
    n_angle = run_metrics(res, tight, plant, 1.0)["constraint_violations"]
    idx = np.searchsorted(res.t, res.control_t - 1e-9)
    tilt = np.abs(res.X[idx][:, [3, 4]]).max(axis=1)
    assert n_angle == int(np.sum(tilt > np.deg2rad(0.5) + 1e-6)) > 0
    narrow = rb.RigidBodyPlant(rb.ME425)
    narrow.u_max = np.full(4, 0.6)                       # below what the regulation commands
    n_motor = run_metrics(res, art, narrow, 1.0)["constraint_violations"]
    assert n_motor == int(np.sum(res.control_u.max(axis=1) > 0.6 + 1e-6)) > 0
    assert art["u_min"] == [0.0] * 4 and art["u_max"] == [1.5] * 4   # the controller's own
    mine = copy.deepcopy(art)
    mine["u_max"] = [0.6] * 4
    assert run_metrics(res, mine, plant, 1.0)["constraint_violations"] == n_motor
