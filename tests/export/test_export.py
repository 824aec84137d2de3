"""``quadsyn export``: the C library builds with the system compiler as C99 with -Werror and as
C++, ships a harness whose ``make test`` passes (recorded Python outputs, 0 heap calls in the
steps, the C++ example caller), every global symbol and macro is prefixed, and the step equals
the Python step on recorded closed-loop runs.

Compiles are slow: every export is exported and built once per session (``exports``); the
tests replay further recordings through the harness already built."""

import json
import re
import shutil
import subprocess

import numpy as np
import pytest
from helpers import run_cli

from quadsyn.artifacts import write_yaml
from quadsyn.controllers import REGISTRY, SynthesisContext
from quadsyn.controllers.artifact import FORMAT, seal
from quadsyn.controllers.baseline import DynamicSpec, KinematicSpec
from quadsyn.export import baseline as ex_base
from quadsyn.export.record import Recorder
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import Lissajous
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

MODEL = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
TABLE2 = Lissajous([3, 3, 1.5, 0.5], [0.4, 0.8, 0.2, 0.3], [3, 0, 8, 0])
X0 = np.array([0, 0, 1, 0, 0, 0, 0, 0.0])
CC, CXX = shutil.which("cc"), shutil.which("g++")
needs_cc = pytest.mark.skipif(CC is None or CXX is None or shutil.which("make") is None
                              or shutil.which("nm") is None,
                              reason="no C/C++ compiler (cc, g++), make or nm")
CXX_MAKE = ["CC=g++ -x c++", "CCLD=g++", "DAQP_CC=cc", "CFLAGS=-O2 -Wall -Wextra -Werror"]


def _make(folder, *args):
    return subprocess.run(["make", "-s", "-j2", *args], cwd=folder, capture_output=True,
                          text=True)


class Built:
    """An export folder after ``make test`` (C99, the Makefile's flags) succeeded."""

    def __init__(self, folder, art):
        self.folder, self.art = folder, art
        self.info = json.loads((folder / "export.json").read_text())
        self.p = self.info["prefix"]
        self.header = (folder / f"{self.p}.h").read_text()
        proc = _make(folder, "test")
        assert proc.returncode == 0, proc.stdout + proc.stderr
        assert "warning" not in proc.stderr, proc.stderr
        self.make_test = proc.stdout
        self.cxx = None

    def replay(self, rows_in, name="in.txt"):
        """The harness's outputs on ``rows_in`` and its timing line."""
        np.savetxt(self.folder / name, np.asarray(rows_in), fmt="%.17g")
        proc = subprocess.run([str(self.folder / "harness"), name, "--passes", "5"],
                              cwd=self.folder, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        return np.loadtxt(proc.stdout.splitlines(), ndmin=2), proc.stderr.strip()

    def allocations(self, rows_in, name="alloc_in.txt"):
        """(init, steps, frees in steps) heap calls of the allocation-counting harness."""
        np.savetxt(self.folder / name, np.asarray(rows_in), fmt="%.17g")
        proc = subprocess.run([str(self.folder / "harness_alloc"), name], cwd=self.folder,
                              capture_output=True, text=True)
        return proc.returncode, allocation_counts(proc.stdout)

    def build_cxx(self):
        """The export built again in a copy, quadsyn's files compiled by ``g++ -x c++`` (DAQP
        as C: its objects, compiled by cc, are kept), then ``make test``: the make output."""
        if self.cxx is None:
            dst = self.folder.parent / (self.folder.name + ".cxx")
            shutil.copytree(self.folder, dst)
            for f in [*dst.glob("*.o"), *dst.glob("*.a"), dst / "harness",
                      dst / "harness_alloc", dst / "example"]:
                f.unlink()
            proc = _make(dst, *CXX_MAKE, "test")
            assert proc.returncode == 0, proc.stdout + proc.stderr
            assert "warning" not in proc.stderr, proc.stderr
            self.cxx = (dst, proc.stdout)
        return self.cxx


def allocation_counts(text):
    m = re.search(r"allocations: init (\d+) \(frees (\d+)\), (\d+) steps (\d+) \(frees (\d+)\)",
                  text)
    assert m, text
    return {"init": int(m[1]), "steps": int(m[3]), "step_allocs": int(m[4]),
            "step_frees": int(m[5])}


@pytest.fixture(scope="session")
def exports(tmp_path_factory):
    """``get(name, artifact)``: the export of ``artifact`` through the CLI, built with
    ``make test``, once per session."""
    root = tmp_path_factory.mktemp("exports")
    done = {}

    def get(name, art):
        if name not in done:                    # sealed, as synthesize writes it
            write_yaml(root / f"{name}.yaml", seal({**art, "format": FORMAT}))
            code, _, err = run_cli("export", root / f"{name}.yaml", "--out", root / name)
            assert code == 0, err
            done[name] = Built(root / name, art)
        return done[name]
    return get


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
    return arts


def replay_report(name, rec, C, U, line):
    """One line: steps, max |C - Python| and the step times (C median from the harness, the
    Python step's median in the recorded run), printed for the report."""
    diff = np.abs(C - U).max()
    py = np.median(rec.step_times) * 1e6
    print(f"{name}: {len(U)} steps, max |C - Python| = {diff:.3g}; {line}; Python step "
          f"median {py:.1f} us")
    return diff


def check_make_test(built, steps_min=20):
    """``make test``'s three lines: the recorded check passed, no heap call in a step, the
    example ran; returns the allocation counts."""
    out = built.make_test
    m = re.search(r"check: (\d+) steps, max \|C - Python\| (\S+) .*: PASS", out)
    assert m, out
    assert int(m[1]) == built.info["test_steps"] >= steps_min
    counts = allocation_counts(out)
    assert counts["steps"] == int(m[1]) and counts["step_allocs"] == counts["step_frees"] == 0
    assert re.search(r"example: 100 steps of \S+ s, last status 0, u =( \S+){4}\n", out), out
    print(f"{built.p} make test:\n{out.strip()}")
    return counts


@needs_cc
@pytest.mark.parametrize("name", ["kin", "dyn", "dyn.nodelay", "dyn.flown", "dyn.flown.nodelay",
                                  "flown"])
def test_exported_baseline_step_equals_python_on_a_closed_loop_run(baselines, exports, name):
    built = exports(name, baselines[name])
    P = built.p.upper()
    for macro in (f"#define {P}_NX 8", f"#define {P}_NU 4", f"#define {P}_N 0",
                  f"#define {P}_N_REF 4", f"#define {P}_OK 0", f"#define {P}_ERROR (-1)"):
        assert macro in built.header
    assert 'extern "C"' in built.header and "omega_ref [rad/s]" in built.header
    assert check_make_test(built)["init"] == 0                # a law: no heap at all
    ctrl = REGISTRY[baselines[name]["type"]].build(baselines[name])
    assert built.info["history_rows"] == ctrl.history.shape[0]
    rec = Recorder(ctrl, ex_base.step_inputs, ex_base.step_outputs)
    res = simulate(MODEL, rec, TABLE2, X0, 10.0, 0.01)
    U = np.array(rec.rows_out)
    np.testing.assert_array_equal(U[:, :4], res.control_u)      # the recorder changed nothing
    C, line = built.replay(rec.rows_in)
    assert C.shape == U.shape == (len(res.control_t), 5)
    assert replay_report(name, rec, C, U, line) <= 1e-9
    assert np.abs(U).max() > 0.5                               # the run does move
    # u_prev is read where the delays are compensated: another previous command (an
    # autopilot's override) changes the command; without compensation nothing reads it
    rows = np.array(rec.rows_in)
    rows[1:, -4:] += 0.3
    moved = np.abs(built.replay(rows, "moved.txt")[0][1:, :4] - U[1:, :4]).max()
    assert moved > 1e-3 if built.art["delay_compensation"] != "none" else moved <= 1e-9
    if "flown" in name:
        assert built.info["law"]["command_derivative"] == "backward_difference"
        assert "mu_c_prev[4]" in built.header and "C mu_c," in built.header
        # the flown options change the command (the check above is not vacuous for them)
        base = REGISTRY[baselines[name]["type"]].build(
            dict(baselines[name], damping="measured", law_model=None,
                 command_derivative="exact"))
        assert np.abs(simulate(MODEL, base, TABLE2, X0, 10.0, 0.01).control_u
                      - U[:, :4]).max() > 0.05


def test_export_refusals(baselines, tmp_path):
    write_yaml(tmp_path / "kin.yaml", seal({**baselines["kin"], "format": FORMAT}))
    (tmp_path / "keep").mkdir()
    (tmp_path / "keep" / "mine.txt").write_text("user file")
    code, _, err = run_cli("export", tmp_path / "kin.yaml", "--out", tmp_path / "keep")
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


def nmpc_artifact(**extra):
    from quadsyn.controllers.base import synthesize_entry
    arts = {"dyn": {"type": "dynamic_compensation", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10],
                    "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1]}}
    return synthesize_entry({"name": "nmpc", "type": "lyapunov_nmpc", "horizon_s": 1.0,
                             "steps": 20, "Q": [2, 2, 2, 10], "R": [0.1] * 4,
                             "u_min": [-3.5, -3.5, -3, -11.5], "u_max": [3.5, 3.5, 3, 11.5],
                             "du_max": [0.5, 0.5, 0.5, 2.0], "lyapunov": {"auxiliary": "dyn"},
                             **extra}, "c", model=MODEL, artifacts=arts)


NMPC_CASES = {"nmpc": {}, "nmpc.ul": {"state_bounds": {"u_l": [-1.0, 1.0]}},
              "nmpc.refresh5": {"hessian_refresh": 5}}


def nmpc_export(exports, name):
    return exports(name, dict(nmpc_artifact(**NMPC_CASES[name]), name=name))


def nmpc_run(art, x0, duration, equal_pairs=None):
    """A closed-loop run of the Python NMPC step recorded for the harness; with a list
    ``equal_pairs`` it also receives, per QP, how many bound pairs of the QP were equal."""
    from quadsyn.controllers.lyapunov_nmpc import build as build_nmpc
    from quadsyn.export import nmpc as ex
    ctrl = build_nmpc(art)
    if equal_pairs is not None:                  # the QP's bounds, as rti.py sets them
        sol, step = ctrl._solver, ctrl._solver.step

        def counting(*a, **k):
            out = step(*a, **k)
            equal_pairs.append(int(np.sum(sol._bl == sol._bu)))
            return out
        sol.step = counting
    rec = Recorder(ctrl, ex.step_inputs, ex.step_outputs)
    res = simulate(MODEL, rec, TABLE2, x0, duration, 0.01)
    return ctrl, rec, res


@needs_cc
@pytest.mark.parametrize("name", list(NMPC_CASES))
def test_exported_nmpc_step_equals_python_on_a_closed_loop_run(exports, name):
    """lyapunov_nmpc (fast, per-axis Lyapunov bounds, delays): the whole C step (step data,
    cold-start roll-out and warm-up iterations, condensing, bounds, DAQP, checks, shift) replays
    the inputs recorded along a 6 s closed-loop run of the Python step and gives its commands,
    statuses (fallbacks), relaxations and Gauss-Newton iterations; with a bound on u_l the
    state rows of the QP too, and the fallbacks (infeasible QPs) and the warm-ups after them;
    with ``hessian_refresh: 5`` the Hessian kept between condensings (Python: adjoint gradient
    and forward prediction; C: the full condensing with the kept H_c)."""
    built = nmpc_export(exports, name)
    assert built.info["qp_solver"]["version"] == "0.11.0"
    assert (built.folder / "daqp" / "LICENSE").read_text().startswith("MIT License")
    ctrl, rec, res = nmpc_run(built.art, X0, 6.0)
    nt = len(ctrl.sample_dt)
    P = built.p.upper()
    assert f"#define {P}_N_REF {nt} " in built.header and f"#define {P}_N {ctrl.N} " in \
        built.header and f"#define {P}_FALLBACK 2" in built.header
    assert "omega_ref [rad/s]" in built.header
    counts = check_make_test(built)
    assert counts["init"] > 0                              # DAQP's workspace, in init
    U = np.array(rec.rows_out)
    np.testing.assert_array_equal(U[:, :4], res.control_u)       # the recorder changed nothing
    assert U[0, 6] > 1                                            # the cold start's warm-up
    if name == "nmpc.ul":                  # fallbacks, and warm-ups when the QP is feasible again
        assert 10 < (U[:, 4] == 2).sum() < 110 and np.any(U[1:, 6] > 1)
    else:
        assert np.all(U[1:, 6] == 1) and not U[:, 4].any()       # then one GN step each
    C, line = built.replay(rec.rows_in)
    assert C.shape == U.shape == (120, 7)
    np.testing.assert_array_equal(C[:, 4:], U[:, 4:])            # status, relaxed, iterations
    assert replay_report(f"{name}", rec, C, U, line) <= 1e-9
    assert np.abs(U[:, :4]).max() > 1.0
    # no heap call in a step, also for the failed QPs of this run (nmpc.ul)
    code, counts = built.allocations(rec.rows_in)
    assert code == 0 and counts["steps"] == 120 and counts["step_allocs"] == 0
    assert counts["step_frees"] == 0


@needs_cc
def test_exported_nmpc_makes_no_heap_call_with_equal_bound_pairs(exports):
    """From 30 m away the auxiliary law saturates: QPs where a bound pair is equal (lb == ub,
    which DAQP holds as an equality) occur; the C step still gives the Python step's commands
    and makes no heap call in any step. (Within 1e-8 here, not 1e-9: at one step of this run
    the two differ by 1.2e-9, a QP solved to DAQP's primal tolerance of 1e-9 from different
    starts, the C step's from an empty working set, the Python step's from the previous one;
    the next step agrees to 1e-13 again.)"""
    built = nmpc_export(exports, "nmpc")
    pairs = []
    ctrl, rec, res = nmpc_run(built.art, np.array([20, -20, 10, 3, 0, 0, 0, 0.0]), 3.0, pairs)
    assert sum(n > 0 for n in pairs) >= 3, pairs
    U = np.array(rec.rows_out)
    C, line = built.replay(rec.rows_in, "far.txt")
    np.testing.assert_array_equal(C[:, 4:], U[:, 4:])
    assert replay_report("nmpc from 30 m", rec, C, U, line) <= 1e-8
    code, counts = built.allocations(rec.rows_in)
    print(f"nmpc from 30 m: {sum(n > 0 for n in pairs)} of {len(pairs)} QPs with an equal "
          f"bound pair; heap calls {counts}")
    assert code == 0 and counts["step_allocs"] == counts["step_frees"] == 0


def test_nmpc_export_refuses_ipopt(tmp_path):
    write_yaml(tmp_path / "ipopt.yaml", seal(dict(nmpc_artifact(), solver="ipopt", format=FORMAT)))
    code, _, err = run_cli("export", tmp_path / "ipopt.yaml", "--out", tmp_path / "o")
    assert code == 2 and "solver 'ipopt' has no C export" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "o").exists()


def lmpc_artifact():
    from quadsyn.controllers.base import synthesize_entry
    return synthesize_entry({"name": "lmpc", "type": "linear_mpc"}, "c")


@needs_cc
@pytest.mark.parametrize("start", [[2, 2, 2], [9, -7, 5]])
def test_exported_linear_mpc_step_equals_python_on_a_closed_loop_run(exports, start):
    """linear_mpc: the whole C step (heading frame, targets, terminal scale, the four QPs solved
    by DAQP warm-started as DaqpQP does, the relaxed solve, the LQR fallback, the merge) on a
    recorded run: from 2 m and 45 deg to a step of the reference, and from far away, where the
    terminal constraint cannot be met (relaxed solves: a failed QP, then DAQP's workspace set
    up again in place, with no heap call)."""
    from quadsyn.controllers import linear_mpc as lm
    from quadsyn.export import linear_mpc as ex
    from quadsyn.models import rigid_body as rb
    from quadsyn.sim.plants import initial_state
    from quadsyn.sim.references import Steps
    built = exports("lmpc", lmpc_artifact())
    assert built.info["qp_solver"]["name"] == "daqp"
    P = built.p.upper()
    assert f"#define {P}_K_F 28" in built.header and "thrust" in built.header
    assert "[0, 1.5] units = [0, 42] N per motor" in built.header
    assert check_make_test(built)["init"] > 0
    ctrl = lm.build(built.art)
    plant = rb.RigidBodyPlant(rb.ME425)
    x0 = initial_state("rigid_body", {"position": start, "yaw_deg": 45}, "initial")
    rec = Recorder(ctrl, ex.step_inputs, ex.step_outputs)
    res = simulate(plant, rec, Steps([0.0, 4.0], [[0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 0.5, 1.0]]),
                   x0, 8.0, 0.01)
    U = np.array(rec.rows_out)
    np.testing.assert_array_equal(U[:, :4], res.control_u)
    C, line = built.replay(rec.rows_in)
    assert C.shape == U.shape == (40, 16)
    np.testing.assert_array_equal(C[:, 8:], U[:, 8:])            # statuses and iterations
    if start[0] > 5:
        assert np.any(U[:, 8:12] == 1)                           # relaxed solves happened
    assert replay_report(f"linear_mpc from {start}", rec, C, U, line) <= 1e-9
    code, counts = built.allocations(rec.rows_in)
    assert code == 0 and counts["step_allocs"] == counts["step_frees"] == 0


# what an export may take from the C library (libc, libm): nothing else is unprefixed
C_LIBRARY = set("""malloc calloc realloc free memcpy memmove memset sqrt fabs fmax fmin exp log
pow sin cos sincos tan atan atan2 tanh sinh cosh asin acos floor ceil""".split())
FAMILIES = {"kin": "kinematic", "dyn.flown": "dynamic compensation", "lmpc": "linear MPC",
            "nmpc": "NMPC"}


def family_export(exports, baselines, name):
    if name == "lmpc":
        return exports("lmpc", lmpc_artifact())
    if name == "nmpc":
        return nmpc_export(exports, "nmpc")
    return exports(name, baselines[name])


@needs_cc
@pytest.mark.parametrize("name", list(FAMILIES))
def test_export_builds_as_cxx_and_every_global_name_is_prefixed(exports, baselines, name):
    """Per family: quadsyn's files compiled as C++ (``g++ -x c++ -Wall -Wextra -Werror``,
    DAQP as C99) pass ``make test`` (harness check, 0 heap calls in the steps, the example);
    ``nm`` finds no global symbol of the library (C and C++ builds) without the prefix and no
    undefined one but the C library's; every macro the header defines (DAQP's included) is
    prefixed."""
    built = family_export(exports, baselines, name)
    p = built.p
    dst, out = built.build_cxx()
    assert re.search(r"check: \d+ steps, .*: PASS", out) and "example: 100 steps" in out
    counts = allocation_counts(out)
    assert counts["step_allocs"] == counts["step_frees"] == 0
    print(f"{FAMILIES[name]} ({p}) as C++: {out.strip()}")
    for folder in (built.folder, dst):
        lib = str(folder / f"lib{p}.a")
        defined = subprocess.run(["nm", "-g", "--defined-only", lib], capture_output=True,
                                 text=True, check=True).stdout
        names = re.findall(r"^\S+ [A-Z] (\S+)$", defined, re.M)
        assert len(names) > 5 and [n for n in names if not n.startswith(p + "_")] == []
        undefined = re.findall(r"^\s+U (\S+)$", subprocess.run(
            ["nm", "-g", "--undefined-only", lib], capture_output=True, text=True,
            check=True).stdout, re.M)
        outside = sorted({n for n in undefined if not n.startswith(p + "_")})
        assert set(outside) <= C_LIBRARY, outside
        print(f"nm {folder.name}/lib{p}.a: {len(names)} global symbols, all {p}_*; "
              f"undefined outside it: {outside}")
    probe = built.folder / "macros.c"
    probe.write_text(f'#include "{p}.h"\n')
    base = built.folder / "base.c"
    base.write_text("#include <stddef.h>\n")
    macros = [set(re.findall(r"#define (\w+)", subprocess.run(
        ["cc", "-dM", "-E", str(f)], capture_output=True, text=True, check=True,
        cwd=built.folder).stdout)) for f in (probe, base)]
    own = macros[0] - macros[1]
    assert len(own) > 8 and [m for m in own if not m.startswith(p.upper() + "_")] == []


@needs_cc
def test_two_exports_with_daqp_link_into_one_cxx_program(exports):
    """The linear MPC and the NMPC (each with its DAQP) in one C++ program: no symbol, type,
    macro or header clash; both step."""
    lm, nm = exports("lmpc", lmpc_artifact()), nmpc_export(exports, "nmpc")
    main = lm.folder.parent / "both.cpp"
    main.write_text(f"""#include <cstdio>
#include "{lm.p}.h"
#include "{nm.p}.h"
static {lm.p}_state a;
static {nm.p}_state b;
int main() {{
    double xa[QS_LMPC_NX] = {{0}}, ra[QS_LMPC_REF_LEN] = {{1, 0, 1, 0}}, ua[QS_LMPC_NU];
    double xb[QS_NMPC_NX] = {{0}}, rb[QS_NMPC_REF_LEN] = {{0}}, up[QS_NMPC_NU] = {{0}};
    double ub[QS_NMPC_NU];
    if ({lm.p}_init(&a) || {nm.p}_init(&b)) return 1;
    int sa = {lm.p}_step(&a, xa, ra, ua, nullptr), sb = {nm.p}_step(&b, xb, rb, up, ub, nullptr);
    std::printf("%d %d %.6g %.6g\\n", sa, sb, ua[0], ub[0]);
    {lm.p}_free(&a);
    {nm.p}_free(&b);
    return sa < 0 || sb < 0;
}}
""")
    exe = main.with_suffix("")
    subprocess.run(["g++", "-std=c++14", "-Wall", "-Wextra", "-Werror", f"-I{lm.folder}",
                    f"-I{nm.folder}", str(main), str(lm.folder / f"lib{lm.p}.a"),
                    str(nm.folder / f"lib{nm.p}.a"), "-lm", "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True)
    assert out.returncode == 0 and len(out.stdout.split()) == 4, out.stdout + out.stderr


@needs_cc
def test_make_test_fails_on_a_wrong_expected_output(exports, baselines):
    """The shipped check can fail: one expected command moved by 1e-3 (beyond the 1e-6
    tolerance) or one status changed makes ``harness`` print FAIL and exit 1."""
    built = exports("kin", baselines["kin"])
    rows = np.loadtxt(built.folder / "test_expected.txt", ndmin=2)
    for col, delta in ((0, 1e-3), (4, 1.0)):
        moved = rows.copy()
        moved[7, col] += delta
        np.savetxt(built.folder / "wrong.txt", moved, fmt="%.17g")
        proc = subprocess.run(["./harness", "test_inputs.txt", "wrong.txt"], cwd=built.folder,
                              capture_output=True, text=True)
        assert proc.returncode == 1 and "1 outputs out of tolerance" in proc.stdout
        assert proc.stdout.rstrip().endswith("FAIL")


def test_daqp_names_are_prefixed_and_nothing_else():
    from quadsyn.export.daqp_copy import daqp_names, prefix_daqp
    names = daqp_names()
    assert {"daqp_solve", "setup_daqp_main", "DAQPWorkspace", "c_float", "DAQP_INF",
            "DAQP_API_H", "reset_daqp_workspace"} <= names
    assert not names & {"timespec", "size_t", "n", "x", "work", "malloc", "main"}
    code = ('#include "api.h"\n#include <math.h>\n#include "mine.h"\n'
            "DAQPWorkspace w; double x = DAQP_INF; c_float *work = 0; daqp_solve(r, &w);\n")
    assert prefix_daqp(code, "qs_a", "daqp/") == (
        '#include "daqp/qs_a_daqp_api.h"\n#include <math.h>\n#include "mine.h"\n'
        "qs_a_DAQPWorkspace w; double x = QS_A_DAQP_INF; qs_a_c_float *work = 0; "
        "qs_a_daqp_solve(r, &w);\n")


def test_unused_casadi_parameters_are_voided():
    from quadsyn.export.c_files import _void_unused
    code = ("static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, "
            "casadi_real* w, int mem) {\n  res[0][0] = arg[0][0];\n  return 0;\n}\n"
            "int f_checkout(void) {\n  return 0;\n}\n")
    out = _void_unused(code)
    assert "  (void)iw; (void)w; (void)mem;\n  res[0][0]" in out
    assert "(void)arg" not in out and "(void)res" not in out
    assert len(re.findall(r"\(void\)\w+;", out)) == 3          # f_checkout(void): no parameter
