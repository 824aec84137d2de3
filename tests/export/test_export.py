"""``quadsyn export``: the C library builds with the system compiler and its step equals the
Python step on a recorded closed-loop run."""

import json
import shutil
import subprocess

import numpy as np
import pytest
from helpers import run_cli

from quadsyn.artifacts import write_yaml
from quadsyn.controllers import REGISTRY, SynthesisContext
from quadsyn.controllers.baseline import DynamicSpec, KinematicSpec
from quadsyn.export.baseline import step_inputs
from quadsyn.export.record import Recorder
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import Lissajous
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

MODEL = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
TABLE2 = Lissajous([3, 3, 1.5, 0.5], [0.4, 0.8, 0.2, 0.3], [3, 0, 8, 0])
X0 = np.array([0, 0, 1, 0, 0, 0, 0, 0.0])
CC = shutil.which("cc")
needs_cc = pytest.mark.skipif(CC is None or shutil.which("make") is None,
                              reason="no C compiler (cc) or make")


@pytest.fixture(scope="module")
def baselines(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ctrl")
    arts = {}
    arts["kin"] = REGISTRY["kinematic"].synthesize(KinematicSpec.parse(
        {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]}, "k"),
        SynthesisContext("k", MODEL, arts))
    arts["dyn"] = REGISTRY["dynamic_compensation"].synthesize(DynamicSpec.parse(
        {"name": "dyn", "type": "dynamic_compensation", "kinematic": "kin",
         "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1]}, "d"), SynthesisContext("d", MODEL, arts))
    arts["dyn.nodelay"] = dict(arts["dyn"], name="dyn.nodelay", delay_compensation="none")
    # the law as the M100 flight code flew it: C mu_c, its own diagonal model, mu_c_dot by
    # backward difference (the C state keeps the previous mu_c)
    arts["dyn.flown"] = REGISTRY["dynamic_compensation"].synthesize(DynamicSpec.parse(
        {"name": "dyn.flown", "type": "dynamic_compensation", "kinematic": "kin",
         "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1], "damping": "commanded",
         "command_derivative": "backward_difference",
         "model": {"M": [0.326, 0.379, 0.414, 0.230], "C": [0.762, 0.828, 0.844, 1.039]}},
        "d"), SynthesisContext("d", MODEL, arts))
    arts["dyn.flown.nodelay"] = dict(arts["dyn.flown"], name="dyn.flown.nodelay",
                                     delay_compensation="none")
    # type flown_law: the law recovered from a (synthetic) closed-loop log
    from helpers import law_flight, write_law_csv

    from quadsyn.controllers.base import synthesize_entry
    write_law_csv(folder / "flight.csv", law_flight(duration=20.0, transient=False))
    arts["flown"] = synthesize_entry({"name": "flown", "type": "flown_law",
                                      "log": {"path": "flight.csv"}}, "f", model=MODEL,
                                     base_dir=folder, folder=folder)
    for name, art in arts.items():
        write_yaml(folder / f"{name}.yaml", art)
    return folder, arts


def build_and_replay(folder, rec):
    """make, then the harness on the recorded inputs: (outputs, stderr line)."""
    proc = subprocess.run(["make", "-s", "-j2"], cwd=folder, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "warning" not in proc.stderr
    rec.write_inputs(folder / "inputs.txt")
    with open(folder / "inputs.txt") as f:
        proc = subprocess.run([str(folder / "harness"), "5"], stdin=f, capture_output=True,
                              text=True)
    assert proc.returncode == 0, proc.stderr
    return np.loadtxt(proc.stdout.splitlines(), ndmin=2), proc.stderr.strip()


@needs_cc
@pytest.mark.parametrize("name", ["kin", "dyn", "dyn.nodelay", "dyn.flown", "dyn.flown.nodelay",
                                  "flown"])
def test_exported_baseline_step_equals_python_on_a_closed_loop_run(baselines, tmp_path, name):
    folder, arts = baselines
    out = tmp_path / "c"
    code, stdout, err = run_cli("export", folder / f"{name}.yaml", "--out", out)
    assert code == 0, err
    info = json.loads((out / "export.json").read_text())
    p = info["prefix"]
    header = (out / f"{p}.h").read_text()
    assert f"{p.upper()}_N_IN 56" in header and "omega_ref [rad/s]" in header
    ctrl = REGISTRY[arts[name]["type"]].build(arts[name])
    assert info["history_rows"] == ctrl.history.shape[0]
    rec = Recorder(ctrl, step_inputs)
    res = simulate(MODEL, rec, TABLE2, X0, 10.0, 0.01)
    U = np.array(rec.rows_out)
    np.testing.assert_array_equal(U, res.control_u)          # the recorder changed nothing
    C, line = build_and_replay(out, rec)
    assert C.shape == U.shape == (len(res.control_t), 4)
    diff = replay_report(name, rec, C, U, line)
    assert diff <= 1e-9
    assert np.abs(U).max() > 0.5                             # the run does move
    if "flown" in name:
        assert info["law"]["command_derivative"] == "backward_difference"
        assert "mu_c_prev[4]" in header and "C mu_c," in header
        # the flown options change the command (the check above is not vacuous for them)
        base = REGISTRY[arts[name]["type"]].build(
            dict(arts[name], damping="measured", law_model=None, command_derivative="exact"))
        assert np.abs(simulate(MODEL, base, TABLE2, X0, 10.0, 0.01).control_u - U).max() > 0.05


def test_export_refusals(baselines, tmp_path):
    folder, _ = baselines
    (tmp_path / "keep").mkdir()
    (tmp_path / "keep" / "mine.txt").write_text("user file")
    code, _, err = run_cli("export", folder / "kin.yaml", "--out", tmp_path / "keep")
    assert code == 2 and "quadsyn did not write" in err and len(err.strip().splitlines()) == 1
    assert (tmp_path / "keep" / "mine.txt").read_text() == "user file"
    code, _, err = run_cli("export", tmp_path / "nope.yaml", "--out", tmp_path / "o")
    assert code == 2 and "no such controller file" in err
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ntype: terminal_region_nmpc\n")
    code, _, err = run_cli("export", bad, "--out", tmp_path / "o")
    assert code == 2 and "has no C export" in err and not (tmp_path / "o").exists()
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: x\ntype: kinematic\nK1: [1, 1, 1, 1]\n")
    code, _, err = run_cli("export", broken, "--out", tmp_path / "o")
    assert code == 2 and "broken.yaml: missing required key 'level'" in err


def replay_report(name, rec, C, U, line):
    """One line: steps, max |C - Python| and the step times (C median from the harness, the
    Python step's median in the recorded run), printed for the report."""
    diff = np.abs(C - U).max()
    py = np.median(rec.step_times) * 1e6
    print(f"{name}: {len(U)} steps, max |C - Python| = {diff:.3g}; {line}; Python step "
          f"median {py:.1f} us")
    return diff


def nmpc_artifact(**extra):
    from quadsyn.controllers.base import synthesize_entry
    arts = {"dyn": {"type": "dynamic_compensation", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10],
                    "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1]}}
    return synthesize_entry({"name": "nmpc", "type": "lyapunov_nmpc", "horizon_s": 1.0,
                             "steps": 20, "Q": [2, 2, 2, 10], "R": [0.1] * 4,
                             "u_min": [-3.5, -3.5, -3, -11.5], "u_max": [3.5, 3.5, 3, 11.5],
                             "du_max": [0.5, 0.5, 0.5, 2.0], "lyapunov": {"auxiliary": "dyn"},
                             **extra}, "c", model=MODEL, artifacts=arts)


@needs_cc
@pytest.mark.parametrize("bounds, refresh", [(None, 1), ({"u_l": [-1.0, 1.0]}, 1), (None, 5)])
def test_exported_nmpc_step_equals_python_on_a_closed_loop_run(tmp_path, bounds, refresh):
    """lyapunov_nmpc (fast, per-axis Lyapunov bounds, delays): the whole C step (step data,
    cold-start roll-out and warm-up iterations, condensing, bounds, DAQP, checks, shift) replays
    the inputs recorded along a 6 s closed-loop run of the Python step and gives its commands,
    fallbacks, Gauss-Newton iterations and relaxations; with a bound on u_l the state rows of
    the QP too, and the fallbacks (infeasible QPs) and the warm-ups after them; with
    ``hessian_refresh: 5`` the Hessian kept between condensings (Python: adjoint gradient and
    forward prediction; C: the full condensing with the kept H_c)."""
    from quadsyn.controllers.lyapunov_nmpc import build as build_nmpc
    from quadsyn.export import nmpc as ex
    nmpc_art = nmpc_artifact(**({"state_bounds": bounds} if bounds else {}),
                             **({"hessian_refresh": refresh} if refresh != 1 else {}))
    write_yaml(tmp_path / "nmpc.yaml", nmpc_art)
    out = tmp_path / "c"
    code, _, err = run_cli("export", tmp_path / "nmpc.yaml", "--out", out)
    assert code == 0, err
    info = json.loads((out / "export.json").read_text())
    assert info["qp_solver"]["version"] == "0.11.0"
    assert (out / "daqp" / "LICENSE").read_text().startswith("MIT License")
    header = (out / f"{info['prefix']}.h").read_text()
    ctrl = build_nmpc(nmpc_art)
    nt = len(ctrl.sample_dt)
    assert "omega_ref [rad/s]" in header and f"{info['prefix'].upper()}_N_IN {8 + 12 * nt}\n" \
        in header
    rec = Recorder(ctrl, ex.step_inputs, ex.step_outputs)
    res = simulate(MODEL, rec, TABLE2, X0, 6.0, 0.01)
    U = np.array(rec.rows_out)
    np.testing.assert_array_equal(U[:, :4], res.control_u)       # the recorder changed nothing
    assert U[0, 5] > 1                                            # the cold start's warm-up
    if bounds is None:
        assert np.all(U[1:, 5] == 1) and not U[:, 4].any()       # then one GN step each
    else:                                  # fallbacks, and warm-ups when the QP is feasible again
        assert 10 < U[:, 4].sum() < 110 and np.any(U[1:, 5] > 1)
    C, line = build_and_replay(out, rec)
    assert C.shape == U.shape == (120, 7)
    np.testing.assert_array_equal(C[:, 4:], U[:, 4:])            # fallback, iterations, relaxed
    diff = replay_report(f"nmpc state_bounds={bounds} hessian_refresh={refresh}", rec, C, U,
                         line)
    assert diff <= 1e-9
    assert np.abs(U[:, :4]).max() > 1.0


def test_nmpc_export_refuses_ipopt(tmp_path):
    write_yaml(tmp_path / "ipopt.yaml", dict(nmpc_artifact(), solver="ipopt"))
    code, _, err = run_cli("export", tmp_path / "ipopt.yaml", "--out", tmp_path / "o")
    assert code == 2 and "solver 'ipopt' has no C export" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "o").exists()


@needs_cc
@pytest.mark.parametrize("start", [[2, 2, 2], [9, -7, 5]])
def test_exported_linear_mpc_step_equals_python_on_a_closed_loop_run(tmp_path, start):
    """linear_mpc: the whole C step (heading frame, targets, terminal scale, the four QPs solved
    by DAQP warm-started as DaqpQP does, the relaxed solve, the LQR fallback, the merge) on a
    recorded run: from 2 m and 45 deg to a step of the reference, and from far away, where the
    terminal constraint cannot be met (relaxed solves)."""
    from quadsyn.controllers import linear_mpc as lm
    from quadsyn.controllers.base import synthesize_entry
    from quadsyn.export import linear_mpc as ex
    from quadsyn.models import rigid_body as rb
    from quadsyn.sim.plants import initial_state
    from quadsyn.sim.references import Steps
    art = synthesize_entry({"name": "lmpc", "type": "linear_mpc"}, "c")
    write_yaml(tmp_path / "lmpc.yaml", art)
    out = tmp_path / "c"
    code, _, err = run_cli("export", tmp_path / "lmpc.yaml", "--out", out)
    assert code == 0, err
    info = json.loads((out / "export.json").read_text())
    assert info["qp_solver"]["name"] == "daqp" and info["n_out"] == 16
    ctrl = lm.build(art)
    plant = rb.RigidBodyPlant(rb.ME425)
    x0 = initial_state("rigid_body", {"position": start, "yaw_deg": 45}, "initial")
    rec = Recorder(ctrl, ex.step_inputs, ex.step_outputs)
    res = simulate(plant, rec, Steps([0.0, 4.0], [[0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 0.5, 1.0]]),
                   x0, 8.0, 0.01)
    U = np.array(rec.rows_out)
    np.testing.assert_array_equal(U[:, :4], res.control_u)
    C, line = build_and_replay(out, rec)
    assert C.shape == U.shape == (40, 16)
    np.testing.assert_array_equal(C[:, 8:], U[:, 8:])            # statuses and iterations
    if start[0] > 5:
        assert np.any(U[:, 8:12] == 1)                           # relaxed solves happened
    diff = replay_report(f"linear_mpc from {start}", rec, C, U, line)
    assert diff <= 1e-9
