"""``model.yaml``'s equations block and ``quadsyn export MODEL.yaml --format ...``: the model
python-control loads has the step response of quadsyn's own simulation, on an M100 model
identified from the real logs.

What is compared: the exported model is eq. 20 linearized about hover. From hover, a step on one
input keeps the identified M100 model (point-of-interest offsets zero) on its linear part
exactly: a step on u_l, u_m or u_n leaves omega = 0 and psi = 0, so every coupling term of
M(omega), C(omega) is zero and J(psi) = J(0); a step on omega_ref leaves u_l = u_m = 0, so x, y
stay 0 whatever psi does. So python-control's response of the exported StateSpace (matrix
exponential, exact for a step) is compared with quadsyn's RK4 simulation of the full nonlinear
model (``VelocityModel.f`` through the delayed hold that validate flies), all 8 states, each
input's delay exact: python-control's undelayed response at s is quadsyn's at s + tau_j (the
hold applies the step at tau_j exactly). The linearization itself, for models whose offsets make
the coupling non-zero, is checked against CasADi's Jacobian of the nonlinear model.
"""

import json
import re
import runpy

import casadi as ca
import numpy as np
import pytest
import yaml
from helpers import M100, needs_m100, run_cli
from typer.testing import CliRunner

from quadsyn.cli import app
from quadsyn.errors import ModelError
from quadsyn.models.equations import (
    COUPLING,
    coupling_terms,
    equations_block,
    hover_linearization,
)
from quadsyn.models.model_file import read_model_file
from quadsyn.models.velocity import (
    AXES,
    VelocityModel,
    damping_matrix,
    inertia_matrix,
)
from quadsyn.sim.rk4 import simulate_open_loop

control = pytest.importorskip("control")
STEP_H, STEP_T = 2e-3, 3.0          # quadsyn's RK4 step and the horizon [s]


def cli(*args):
    """The CLI in-process (cheap): (exit code, stdout, stderr)."""
    r = CliRunner().invoke(app, [str(a) for a in args])
    return r.exit_code, r.stdout, r.stderr


def coupled_model(second_order=False, seed=1):
    """A model with offsets, so that every coupling term is non-zero."""
    rng = np.random.default_rng(seed)
    p = rng.uniform(0.1, 0.9, 18)
    return VelocityModel(p, [0.2, 0.1, 0.15, 0.05], dx=0.3, dy=-0.2,
                         structure="second_order" if second_order else "full",
                         j2=[0.02, 0.03, 0.01, 0.04] if second_order else None)


@pytest.fixture(scope="session")
def m100_model(tmp_path_factory):
    """The M100 model identified from Test2 (validated on Test4) by the CLI: its model.yaml."""
    if not (M100 / "Test2.mat").is_file():
        pytest.skip("real M100 logs not found in ../shared/data")
    folder = tmp_path_factory.mktemp("m100-identify")
    (folder / "r.yaml").write_text(
        f"name: m100\nidentify: {{logs: [{M100 / 'Test2.mat'}], "
        f"validation_logs: [{M100 / 'Test4.mat'}]}}\n")
    code, _, err = run_cli("-q", "identify", folder / "r.yaml", "--out", folder / "id")
    assert code == 0, err
    return folder / "id" / "model.yaml"


@pytest.fixture(scope="session")
def exported(m100_model, tmp_path_factory):
    """The identified model exported in each format: format -> the file written."""
    out = {}
    for fmt, name in (("python-control", "quadsyn_model.py"), ("matlab", "quadsyn_model.m"),
                      ("json", "quadsyn_model.json")):
        folder = tmp_path_factory.mktemp(f"export-{fmt}") / "out"
        run = run_cli if fmt == "python-control" else cli     # one as `python -m quadsyn.cli`
        code, stdout, err = run("export", m100_model, "--format", fmt, "--out", folder)
        assert code == 0, err
        assert stdout.strip() == f"export: wrote {folder / name}"
        out[fmt] = folder / name
    return out


# -- the equations block ----------------------------------------------------------------------
@pytest.mark.parametrize("omega", [-2.0, 0.0, 0.7, 3.1])
def test_coupling_table_rebuilds_M_and_C(omega):
    """The diagonal plus the coupling terms, as the block states them, are M(omega), C(omega)
    of the model's own equations."""
    m = coupled_model()
    block = equations_block(m)
    idx = {a: i for i, a in enumerate(AXES)}
    built = {"M": np.zeros((4, 4)), "C": np.zeros((4, 4))}
    for axis, entry in block["axes"].items():
        mm, cc = entry["transfer_function"]["den"]
        built["M"][idx[axis], idx[axis]] = mm
        built["C"][idx[axis], idx[axis]] = cc
    for term in block["coupling"]:
        built[term["matrix"]][idx[term["row"]], idx[term["column"]]] += \
            term["coefficient"] * omega ** term["omega_power"]
    np.testing.assert_allclose(built["M"], inertia_matrix(m.params, omega, m.dx, m.dy),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(built["C"], damping_matrix(m.params, omega, m.dx, m.dy),
                               rtol=0, atol=1e-15)
    assert len(COUPLING) == 10 and all(t["coefficient"] != 0 for t in coupling_terms(m))


@pytest.mark.parametrize("second_order", [False, True])
def test_hover_linearization_is_the_jacobian_of_the_nonlinear_model(second_order):
    m = coupled_model(second_order)
    psi0 = 0.7
    lin = hover_linearization(m, psi0)
    nx = lin["A"].shape[0]
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", 4)
    f = m.f_casadi(x, u)
    jac = ca.Function("j", [x, u], [ca.jacobian(f, x), ca.jacobian(f, u)])
    x0 = np.zeros(nx)
    x0[3] = psi0
    A, B = (np.array(v) for v in jac(x0, np.zeros(4)))
    np.testing.assert_allclose(lin["A"], A, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(lin["B"], B, rtol=1e-13, atol=1e-13)
    assert lin["states"] == list(m.state_names) and lin["input_delay_s"] == [0.2, 0.1, 0.15,
                                                                               0.05]


@needs_m100
def test_identified_model_yaml_carries_the_equations(m100_model):
    doc = yaml.safe_load(m100_model.read_text())
    assert doc["format"] == 2
    eq = doc["equations"]
    p, d = doc["params"], doc["delay_s"]
    assert eq["form"].startswith("M(omega) mu_dot + C(omega) mu = mu_ref(t - tau)")
    for axis, (mm, cc) in zip(AXES, (("p1", "p9"), ("p3", "p11"), ("p5", "p13"),
                                      ("p8", "p18"))):
        entry = eq["axes"][axis]
        assert entry["params"] == {"M": mm, "C": cc}
        assert entry["transfer_function"] == {"num": [1.0], "den": [p[mm], p[cc]],
                                              "delay_s": d[axis]}
    assert [(t["matrix"], t["row"], t["column"], t["param"]) for t in eq["coupling"]][:2] == \
        [("M", "u_l", "omega", "p2"), ("M", "u_m", "omega", "p4")]
    assert all(t["coefficient"] == 0.0 for t in eq["coupling"])      # offsets zero
    read_model_file(m100_model)                                       # reads back


@needs_m100
def test_equations_block_checked_when_read(m100_model, tmp_path):
    doc = yaml.safe_load(m100_model.read_text())
    path = tmp_path / "m.yaml"

    def write(d):
        path.write_text(yaml.safe_dump(d, sort_keys=False))
        return path
    edited = json.loads(json.dumps(doc))
    edited["params"]["p9"] = 0.9                      # params edited, the block not
    with pytest.raises(ModelError, match=r"m\.yaml: equations\.axes\.u_l\.transfer_function\."
                                         r"den\[1\] is 0\.898.* but params, delay_s and "
                                         r"point_of_interest give 0\.9; .*remove it"):
        read_model_file(write(edited))
    del edited["equations"]                           # without the block: params are the model
    assert read_model_file(write(edited))["params"]["p9"] == 0.9
    old = {k: v for k, v in doc.items() if k != "equations"}
    old["format"] = 1                                 # a file of the first format
    read_model_file(write(old))
    edited = json.loads(json.dumps(doc))
    edited["equations"]["coupling"][0]["param"] = "p3"
    with pytest.raises(ModelError, match=r"equations\.coupling\[0\]\.param is 'p3' but .* "
                                         r"give 'p2'"):
        read_model_file(write(edited))
    with pytest.raises(ModelError, match=r"format is 3 but this quadsyn reads model files of "
                                         r"format 2 at most"):
        read_model_file(write({**doc, "format": 3}))


# -- python-control and quadsyn's simulation --------------------------------------------------
def quadsyn_steps(model: VelocityModel, T: np.ndarray) -> np.ndarray:
    """quadsyn's simulation of a unit step on each input from hover, sent at t = 0, on the
    grid tau_j + T of input j: shape (states, 4 inputs, len(T))."""
    nx = len(model.state_names)
    out = np.empty((nx, 4, T.shape[0]))
    for j in range(4):
        t = np.concatenate([[0.0], model.delay_s[j] + T])
        u = np.zeros((t.shape[0], 4))
        u[:, j] = 1.0
        X = simulate_open_loop(model.f, np.zeros(nx), t, u, model.delay_s,
                               history=(np.array([-1.0]), np.zeros((1, 4))))
        out[:, j, :] = X[1:].T
    return out


@pytest.fixture(scope="session")
def quadsyn_response(m100_model):
    model = VelocityModel.from_dict(read_model_file(m100_model))
    T = np.arange(0.0, STEP_T + STEP_H / 2, STEP_H)
    return model, T, quadsyn_steps(model, T)


@needs_m100
@pytest.mark.parametrize("fmt", ["python-control", "json"])
def test_python_control_step_response_matches_quadsyn_to_1e_9(exported, quadsyn_response, fmt):
    model, T, ours = quadsyn_response
    if fmt == "python-control":
        mod = runpy.run_path(str(exported[fmt]))
        sys_, delays = mod["sys"], list(mod["INPUT_DELAY_S"].values())
    else:
        d = json.loads(exported[fmt].read_text())
        sys_ = control.ss(d["A"], d["B"], d["C"], d["D"], states=d["states"],
                          inputs=d["inputs"], outputs=d["outputs"])
        delays = d["input_delay_s"]
    assert isinstance(sys_, control.StateSpace) and sys_.ninputs == 4 and sys_.noutputs == 8
    assert delays == model.delay_s.tolist()
    theirs = control.step_response(sys_, T=T).outputs                 # (8, 4, len(T))
    diff = np.max(np.abs(theirs - ours))
    per_input = np.max(np.abs(theirs - ours), axis=(0, 2))
    print(f"{fmt}: max |python-control - quadsyn| over 8 states x 4 input steps, "
          f"{STEP_T:g} s: {diff:.3g} (per input {np.array2string(per_input, precision=2)})")
    assert diff <= 1e-9
    # the response is not trivially zero: each axis reaches its gain 1 / c
    gains = 1.0 / model.params[[8, 10, 12, 17]]
    np.testing.assert_allclose(ours[[4, 5, 6, 7], [0, 1, 2, 3], -1], gains, rtol=1e-3)


def test_second_order_model_exported_to_json_steps_as_quadsyn(tmp_path):
    """A second_order model (12 states, J2 s^2 + m s + c per axis) written as identify writes
    it, exported, loaded by python-control, stepped against quadsyn's simulation."""
    from quadsyn.artifacts import write_yaml
    from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS
    model = VelocityModel(TRUE_PARAMS, TRUE_DELAY, structure="second_order",
                          j2=[0.01, 0.012, 0.02, 0.008])
    doc = {**model.to_dict(), "equations": equations_block(model), "format": 2}
    write_yaml(tmp_path / "model.yaml", doc)
    code, _, err = cli("export", tmp_path / "model.yaml", "--format", "json", "--out",
                       tmp_path / "o")
    assert code == 0, err
    d = json.loads((tmp_path / "o" / "quadsyn_model.json").read_text())
    assert d["states"][8:] == ["u_l_dot", "u_m_dot", "u_n_dot", "omega_dot"]
    assert d["transfer_functions"]["u_n"]["den"] == [0.02, TRUE_PARAMS[4], TRUE_PARAMS[12]]
    sys_ = control.ss(d["A"], d["B"], d["C"], d["D"])
    T = np.arange(0.0, 2.0 + 1e-4, 5e-4)               # poles near 11 rad/s: a finer RK4
    diff = np.max(np.abs(control.step_response(sys_, T=T).outputs - quadsyn_steps(model, T)))
    print(f"second_order: max |python-control - quadsyn| {diff:.3g}")
    assert diff <= 1e-9


@needs_m100
def test_python_control_axes_and_pade_form(exported, quadsyn_response):
    model, T, ours = quadsyn_response
    mod = runpy.run_path(str(exported["python-control"]))
    for i, axis in enumerate(AXES):
        tf = mod["axes"][axis]
        assert tf.input_labels == [f"{axis}_ref"] and tf.output_labels == [axis]
        y = control.step_response(tf, T=T).outputs
        assert np.max(np.abs(y - ours[4 + i, i])) <= 1e-9
    pade = mod["pade_delayed"](8)
    y = control.step_response(pade, T=T).outputs
    # ours[:, j] is the undelayed response on T (sampled at tau_j + T): delayed, it is the
    # response at T of the model with the exact delay
    err = []
    for j in range(4):
        exact = np.array([np.interp(T - model.delay_s[j], T, ours[k, j], left=0.0)
                          for k in range(8)])
        err.append(np.max(np.abs(y[:, j] - exact)[:, T > model.delay_s[j] + 0.1]))
    print(f"Pade order 8 vs the exact delays (after 0.1 s): {np.array2string(np.array(err))}")
    assert max(err) < 1e-3


@needs_m100
def test_matlab_script_holds_the_same_model(exported):
    """No MATLAB here: the script is read back (its matrices, delays and tf objects) and
    compared with the JSON export."""
    text = exported["matlab"].read_text()
    d = json.loads(exported["json"].read_text())

    def matrix(name):
        body = re.search(rf"^{name} = \[(.*?)\];", text, re.S | re.M).group(1)
        return np.array([[float(v) for v in row.split()] for row in body.split(";")])
    for name in "ABCD":
        np.testing.assert_array_equal(matrix(name), np.array(d[name]))
    assert re.search(r"sys = ss\(A, B, C, D, 'StateName', \{'x', 'y', 'z', 'psi', 'u_l', "
                     r"'u_m', 'u_n', 'omega'\}", text)
    delays = re.search(r"'InputDelay', \[([^\]]*)\]'\);", text).group(1).split()
    assert [float(v) for v in delays] == d["input_delay_s"]
    for axis, tf in d["transfer_functions"].items():
        m = re.search(rf"^G_{axis} = tf\(\[([^\]]*)\], \[([^\]]*)\], 'InputDelay', ([^,]+), "
                      rf"'InputName', '{axis}_ref', 'OutputName', '{axis}'\);", text, re.M)
        assert [float(v) for v in m.group(2).split()] == tf["den"]
        assert float(m.group(3)) == tf["delay_s"]
    assert "G = append(G_u_l, G_u_m, G_u_n, G_omega);" in text


# -- the command line -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def controller_yaml(tmp_path_factory):
    from quadsyn.artifacts import write_yaml
    from quadsyn.controllers import REGISTRY, SynthesisContext
    from quadsyn.controllers.baseline import KinematicSpec
    from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS
    art = REGISTRY["kinematic"].synthesize(KinematicSpec.parse(
        {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]}, "k"),
        SynthesisContext("k", VelocityModel(TRUE_PARAMS, TRUE_DELAY), {}))
    path = tmp_path_factory.mktemp("ctrl") / "kin.yaml"
    write_yaml(path, art)
    return path


@needs_m100
def test_export_dispatch_and_bad_input_exit_2(m100_model, controller_yaml, tmp_path):
    cases = [
        (("export", controller_yaml, "--format", "json", "--out", tmp_path / "a"),
         r"kin\.yaml: is a controller \(type 'kinematic'\); --format writes a model\.yaml"),
        (("export", m100_model, "--out", tmp_path / "b"),
         r"model\.yaml: is a model file: --format python-control, matlab or json says what "
         r"to write"),
        (("export", m100_model, "--format", "simulink", "--out", tmp_path / "c"),
         r"--format should be one of python-control, matlab, json but is 'simulink'"),
        (("export", tmp_path / "none.yaml", "--format", "json", "--out", tmp_path / "d"),
         r"none\.yaml: no such model file"),
    ]
    for args, message in cases:
        code, stdout, err = cli(*args)
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1 and re.search(message, lines[0]), (code, err)
        assert stdout == ""
    assert not any((tmp_path / n).exists() for n in "abcd")          # nothing written
    user = tmp_path / "mine"
    user.mkdir()
    (user / "notes.txt").write_text("mine")
    code, _, err = cli("export", m100_model, "--format", "json", "--out", user)
    assert code == 2 and "holds files quadsyn did not write (e.g. 'notes.txt')" in err
    assert (user / "notes.txt").read_text() == "mine" and len(list(user.iterdir())) == 1
    again = tmp_path / "again"
    for _ in range(2):                                 # its own folder is replaced
        code, _, err = cli("export", m100_model, "--format", "matlab", "--out", again)
        assert code == 0, err
    assert sorted(p.name for p in again.iterdir() if not p.name.startswith(".")) == \
        ["quadsyn_model.m"]
