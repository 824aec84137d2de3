"""Every recipe error a recipe alone can show is raised when it is loaded: a table of bad recipes,
one or more per element kind, each refused by ``quadsyn check`` with exit code 2 and one line
naming the key path, what was found and what was expected."""

import copy
import re

import pytest
import yaml
from helpers import ROOT, run_cli
from typer.testing import CliRunner

from quadsyn.cli import app

MODEL = yaml.safe_dump({
    "kind": "velocity", "structure": "diagonal",
    "params": {f"p{i}": (1.0 if i in (1, 3, 5, 8, 9, 11, 13, 18) else 0.0) for i in range(1, 19)},
    "delay_s": {"u_l": 0.0, "u_m": 0.0, "u_n": 0.0, "omega": 0.0},
    "point_of_interest": {"dx": 0.0, "dy": 0.0}})

VELOCITY = {
    "name": "vel", "model": "model.yaml",
    "synthesize": {"controllers": [
        {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]},
        {"name": "dyn", "type": "dynamic_compensation", "kinematic": "kin",
         "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1]},
        {"name": "nmpc", "type": "lyapunov_nmpc", "horizon_s": 1.0, "steps": 20,
         "Q": [1, 1, 1, 1], "R": [0.1] * 4, "u_min": [-2] * 4, "u_max": [2] * 4,
         "lyapunov": {"auxiliary": "dyn"}}]},
    "validate": {"dt": 0.01, "scenarios": [
        {"name": "liss", "duration_s": 5, "plant": "model",
         "reference": {"type": "lissajous", "x": [1, 0.4, 0], "y": [1, 0.8, 0], "z": 1},
         "initial": {"eta": [0, 0, 1, 0]}, "controllers": ["kin", "dyn", "nmpc"]}]}}

THRUST = {
    "name": "thrust",
    "synthesize": {"controllers": [
        {"name": "trn", "type": "terminal_region_nmpc", "poles": [[-16, -0.5]] * 3,
         "delta_s": 0.1, "X": [0.066] * 3, "V": [0.033] * 3},
        {"name": "qih", "type": "quasi_infinite_nmpc", "K": "lqr", "delta_s": 0.1}]},
    "validate": {"scenarios": [
        {"name": "hover", "duration_s": 2, "plant": "translational",
         "reference": {"type": "setpoint", "position": [0, 0, 0]},
         "initial": {"position": [0.1, 0, 0]}, "controllers": ["trn", "qih"]}]}}

MOTOR = {
    "name": "motor",
    "synthesize": {"controllers": [
        {"name": "lmpc", "type": "linear_mpc"},
        {"name": "of", "type": "offset_free_mpc", "observer": {"type": "pole_placement"}},
        {"name": "n", "type": "full_state_nmpc"}]},
    "validate": {"scenarios": [
        {"name": "path", "duration_s": 3, "plant": {"type": "rigid_body", "thrust_bias": -0.1},
         "reference": {"type": "steps", "times": [0, 1], "positions": [[0, 0, 1], [1, 0, 1]]},
         "initial": {"position": [0, 0, 0], "yaw_deg": 10}, "controllers": ["lmpc", "of", "n"]}]}}

IDENT = {"name": "ident", "identify": {"logs": ["bad.csv"]}}

DELETE = object()
C = ("synthesize", "controllers")
S = ("validate", "scenarios", 0)


def patched(base, *changes):
    """A deep copy of ``base`` with each (path, value) set (``DELETE`` removes the key)."""
    doc = copy.deepcopy(base)
    for path, value in changes:
        node = doc
        for p in path[:-1]:
            node = node[p]
        if value is DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value
    return doc


# (element kind, recipe, pattern of the one error line after "error: <path>: ")
CASES = [
    # -- controllers, every family --------------------------------------------------------
    ("kinematic", patched(VELOCITY, ((*C, 0, "K1"), [1, 1, 0, 1])),
     r"synthesize\.controllers\[0\]\.K1 should be positive definite \(a positive diagonal\) "
     r"but is \[1\.0, 1\.0, 0\.0, 1\.0\]"),
    ("kinematic", patched(VELOCITY, ((*C, 0, "K2"), "abc")),
     r"synthesize\.controllers\[0\]\.K2 should be a number or a list of numbers but is 'abc'"),
    ("kinematic", patched(VELOCITY, ((*C, 0, "perod_s"), 0.1)),
     r"synthesize\.controllers\[0\]: unknown key 'perod_s' \(did you mean 'period_s'\?"),
    ("dynamic_compensation", patched(VELOCITY, ((*C, 1, "kinematic"), "nope")),
     r"synthesize\.controllers\[1\]\.kinematic: 'nope' is not a kinematic controller listed "
     r"before it"),
    ("dynamic_compensation", patched(VELOCITY, ((*C, 1, "delay_compensation"), "maybe")),
     r"synthesize\.controllers\[1\]\.delay_compensation should be one of predict, none but is "
     r"'maybe'"),
    ("lyapunov_nmpc", patched(VELOCITY, ((*C, 2, "steps"), 0)),
     r"synthesize\.controllers\[2\]\.steps should be at least 1 but is 0"),
    ("lyapunov_nmpc", patched(VELOCITY, ((*C, 2, "steps"), 2.5)),
     r"synthesize\.controllers\[2\]\.steps should be an integer but is 2\.5"),
    ("lyapunov_nmpc", patched(VELOCITY, ((*C, 2, "u_min"), [-2, -2, 3, -2])),
     r"synthesize\.controllers\[2\]: u_min\[2\] = 3 is not below u_max\[2\] = 2"),
    ("lyapunov_nmpc", patched(VELOCITY, ((*C, 2, "period_s"), 0.07)),
     r"synthesize\.controllers\[2\]\.period_s = 0\.07 should be a whole number of shooting "
     r"intervals \(horizon_s / steps = 0\.05\)"),
    ("lyapunov_nmpc", patched(VELOCITY, ((*C, 2, "Q"), [1, 1, 1])),
     r"synthesize\.controllers\[2\]\.Q has shape \(3,\) but should be \(4,\)"),
    ("lyapunov_nmpc", patched(VELOCITY, ((*C, 2, "lyapunov", "rho"), 1.5)),
     r"synthesize\.controllers\[2\]\.lyapunov\.rho should be in \[0, 1\) but is 1\.5"),
    ("lyapunov_nmpc", patched(VELOCITY, ((*C, 2, "state_bounds"), {"x": [1, -1]})),
     r"synthesize\.controllers\[2\]\.state_bounds\.x: lower bound 1 is not below upper "
     r"bound -1"),
    ("lyapunov_nmpc", patched(VELOCITY, ((*C, 2, "state_bounds"), {"speed": [0, 1]})),
     r"synthesize\.controllers\[2\]\.state_bounds: unknown key 'speed'"),
    ("terminal_region_nmpc", patched(THRUST, ((*C, 0, "horizon_s"), 1.05)),
     r"synthesize\.controllers\[0\]\.horizon_s = 1\.05 should be a whole multiple of "
     r"delta_s = 0\.1"),
    ("terminal_region_nmpc", patched(THRUST, ((*C, 0, "X"), "auto")),
     r"synthesize\.controllers\[0\]: X and V should both be 'auto' or both be lists"),
    ("terminal_region_nmpc", patched(THRUST, ((*C, 0, "poles"), [[-16, -0.5]] * 2)),
     r"synthesize\.controllers\[0\]\.poles has shape \(2, 2\) but should be \(3, 2\)"),
    ("terminal_region_nmpc", patched(THRUST, ((*C, 0, "T_limit"), 9.0)),
     r"synthesize\.controllers\[0\]\.T_limit = 9 should exceed g = 9\.81"),
    ("terminal_region_nmpc", patched(THRUST, ((*C, 0, "U"), "manual")),
     r"synthesize\.controllers\[0\]\.U should be 'auto' or a value but is 'manual'"),
    ("terminal_region_nmpc", patched(THRUST, ((*C, 0, "dual_mode"), "yes")),
     r"synthesize\.controllers\[0\]\.dual_mode should be true or false but is 'yes'"),
    ("quasi_infinite_nmpc", patched(THRUST, ((*C, 1, "K"), [[0, 0, -4]])),
     r"synthesize\.controllers\[1\]\.K has shape \(1, 3\) but should be \(3, 6\)"),
    ("quasi_infinite_nmpc", patched(THRUST, ((*C, 1, "R"), [[1, 0, 0], [0, 1, 0], [0, 0, -1]])),
     r"synthesize\.controllers\[1\]\.R should be positive definite but its smallest "
     r"eigenvalue is -1"),
    ("quasi_infinite_nmpc", patched(THRUST, ((*C, 1, "alpha_condition"), "exactly")),
     r"synthesize\.controllers\[1\]\.alpha_condition should be one of exact, lipschitz but is "
     r"'exactly' \(did you mean 'exact'\?\)"),
    ("linear_mpc", patched(MOTOR, ((*C, 0, "Q"), {"z": [[1, 0], [0]]})),
     r"synthesize\.controllers\[0\]\.Q\.z should be a list of equal-length rows but its rows "
     r"have lengths \[2, 1\]"),
    ("linear_mpc", patched(MOTOR, ((*C, 0, "Q"), "abc")),
     r"synthesize\.controllers\[0\]\.Q should be a mapping but is str"),
    ("linear_mpc", patched(MOTOR, ((*C, 0, "Q"), {"x": [1, 1, 1]})),
     r"synthesize\.controllers\[0\]\.Q\.x has shape \(3,\) but should be \(4,\)"),
    ("linear_mpc", patched(MOTOR, ((*C, 0, "output_limits"), {"z": [0.5, 2.0]})),
     r"synthesize\.controllers\[0\]\.output_limits\.z = \[0\.5, 2\] leaves no invariant "
     r"terminal set"),
    ("linear_mpc", patched(MOTOR, ((*C, 0, "airframe"), "boeing747")),
     r"synthesize\.controllers\[0\]\.airframe should be one of me425, crazyflie2, m100, "
     r"default but is 'boeing747'"),
    ("linear_mpc", patched(MOTOR, ((*C, 0, "airframe"), {"base": "me425", "mass": 100})),
     r"synthesize\.controllers\[0\]\.airframe: airframe me425\+custom: hover needs u = "
     r"8\.758929 per motor"),
    ("linear_mpc", patched(MOTOR, ((*C, 0, "angle_tightening_deg"), 3)),
     r"synthesize\.controllers\[0\]\.angle_tightening_deg \(3\) should be below "
     r"angle_limit_deg \(2\)"),
    ("linear_mpc", patched(MOTOR, ((*C, 0, "input_share"), {"F": 1.0})),
     r"synthesize\.controllers\[0\]\.input_share: the inputs acting on motor 1 take 1\.5 of "
     r"its headroom \(at most 1\)"),
    ("offset_free_mpc", patched(MOTOR, ((*C, 1, "observer", "poles"), [0.5, 0.6, 1.2])),
     r"synthesize\.controllers\[1\]\.observer\.poles should lie inside the unit circle"),
    ("offset_free_mpc", patched(MOTOR, ((*C, 1, "observer", "type"), "luenberger")),
     r"synthesize\.controllers\[1\]\.observer\.type should be one of pole_placement, kalman"),
    ("offset_free_mpc", patched(MOTOR, ((*C, 1, "observer"), {"type": "kalman",
                                                               "poles": [0.5, 0.6, 0.7]})),
     r"synthesize\.controllers\[1\]\.observer\.poles is a key of observer type pole_placement"),
    ("full_state_nmpc", patched(MOTOR, ((*C, 2, "solver"), "snopt")),
     r"synthesize\.controllers\[2\]\.solver should be one of ipopt but is 'snopt'"),
    ("full_state_nmpc", patched(MOTOR, ((*C, 2, "Q"), [1] * 11)),
     r"synthesize\.controllers\[2\]\.Q has shape \(11,\) but should be \(12,\)"),
    ("controller", patched(VELOCITY, ((*C, 0, "type"), "kinematik")),
     r"synthesize\.controllers\[0\]\.type should be one of .* \(did you mean 'kinematic'\?\)"),
    ("controller", patched(VELOCITY, ((*C, 1, "name"), "kin")),
     r"synthesize\.controllers\[1\]\.name: controller name 'kin' is used twice"),
    ("controller", patched(VELOCITY, ((*C, 1, "name"), "Kin")),
     r"synthesize\.controllers\[1\]\.name: controller name 'Kin' is used twice \(also "
     r"synthesize\.controllers\[0\] as 'kin'; names that differ only in case are one file"),
    ("controller", patched(VELOCITY, ((*C, 2, "name"), "kin")),
     r"synthesize\.controllers\[2\]\.name: controller name 'kin' is used twice \(also "
     r"synthesize\.controllers\[0\]\)$"),
    ("controller", patched(VELOCITY, ((*C, 0, "name"), "a/b")),
     r"synthesize\.controllers\[0\]\.name should be a name of 1-64 letters"),
    # -- cross-references --------------------------------------------------------------------
    ("cross-reference", patched(VELOCITY, ((*C, 2, "lyapunov", "auxiliary"), "kin")),
     r"synthesize\.controllers\[2\]\.lyapunov\.auxiliary: 'kin' is not a dynamic_compensation "
     r"controller listed before it"),
    ("cross-reference", patched(VELOCITY, (("vehicle",), {"dx": 0.1})),
     r"synthesize\.controllers\[2\]: lyapunov_nmpc needs point-of-interest offsets 0 \(it is "
     r"built on the decoupled model\) but vehicle has dx = 0\.1$"),
    ("cross-reference", patched(VELOCITY, ((*S, "controllers"), ["kin", "ghost"])),
     r"validate\.scenarios\[0\]\.controllers\[1\]: 'ghost' is not a controller of "
     r"synthesize\.controllers \(have dyn, kin, nmpc\)"),
    ("cross-reference", patched(MOTOR, ((*S, "plant"), "translational"),
                                ((*S, "initial"), {"position": [0, 0, 0]})),
     r"validate\.scenarios\[0\]\.controllers\[0\]: controller 'lmpc' commands the motor level "
     r"but plant 'translational' takes thrust_attitude inputs"),
    # -- identify: ULog topic instances (multi_id) ---------------------------------------------
    ("identify", patched(IDENT, (("identify", "instances"), {"vehicle_gps_position": 0})),
     r"identify\.instances: unknown topic 'vehicle_gps_position' \(quadsyn reads "
     r"vehicle_local_position, vehicle_attitude, trajectory_setpoint, "
     r"vehicle_local_position_setpoint, vehicle_angular_velocity\)"),
    ("identify", patched(IDENT, (("identify", "instances"), [0])),
     r"identify\.instances should map ULog topic names to instance numbers \(multi_id\)"),
    ("identify", patched(IDENT, (("identify", "logs"), [
        {"path": "bad.csv", "instances": {"vehicle_local_position": -1}}])),
     r"identify\.logs\[0\]\.instances\.vehicle_local_position should be an instance number "
     r"\(multi_id, an integer 0\.\.255\) but is -1"),
    ("identify", patched(IDENT, (("identify", "logs"), [
        {"path": "bad.csv", "instances": {"vehicle_attitude": True}}])),
     r"identify\.logs\[0\]\.instances\.vehicle_attitude should be an instance number"),
    ("identify", patched(IDENT, (("identify", "logs"), [
        {"path": "bad.csv", "columns": {}, "instances": {"vehicle_attitude": 0}}])),
     r"identify\.logs\[0\]: give the mappings of one format: columns \(csv\), variables "
     r"\(mat\), topics \(rosbag\), or topics, fields and instances \(ulog\); not columns "
     r"and instances"),
    ("identify", patched(IDENT, (("identify", "logs"), [
        {"path": "bad.csv", "variables": {}, "fields": {"vehicle_attitude": {"q[0]": "q0"}}}])),
     r"identify\.logs\[0\]: give the mappings of one format: .*; not variables and fields"),
    ("identify", patched(IDENT, (("identify", "topics"), {"comands": "/cmd"})),
     r"identify\.topics: unknown key 'comands' \(ROS bag roles: .*\) \(did you mean "
     r"'commands'\?\)"),
    ("identify", patched(IDENT, (("identify", "fields"), {"trajectory_setpoint": {"v_x": "a"}})),
     r"identify\.fields\.trajectory_setpoint: unknown field 'v_x' \(quadsyn reads timestamp, "
     r"vx, vy, vz, yawspeed\) \(did you mean 'vx'\?\)"),
    ("identify", patched(IDENT, (("identify", "fields"), {"vehicle_attitude": {"q[0]": 3}})),
     r"identify\.fields\.vehicle_attitude\.q\[0\] should be the log's field name but is 3"),
    # -- missing files ---------------------------------------------------------------------------
    ("file", patched(VELOCITY, (("model",), "missing.yaml")),
     r"model: file .*missing\.yaml does not exist \(expected a model\.yaml\)"),
    ("file", patched(VELOCITY, ((*S, "plant"), {"type": "model", "path": "other.yaml"})),
     r"validate\.scenarios\[0\]\.plant\.path: file .*other\.yaml does not exist"),
    ("file", patched(VELOCITY, ((*S, "reference"), {"type": "csv", "path": "ref.csv"})),
     r"validate\.scenarios\[0\]\.reference\.path: file .*ref\.csv does not exist"),
    ("file", patched(VELOCITY, ((*S, "reference"), {"type": "csv", "path": "bad.csv"})),
     r"validate\.scenarios\[0\]\.reference\.path: .*bad\.csv has no column 'z' \(a reference "
     r"CSV needs t, x, y, z, psi\)"),
    # -- plants, every kind ----------------------------------------------------------------------
    ("plant model", patched(VELOCITY, ((*S, "plant"), {"type": "model", "file": "m.yaml"})),
     r"validate\.scenarios\[0\]\.plant: unknown key 'file'"),
    ("plant translational", patched(THRUST, ((*S, "plant"), {"type": "translational",
                                                              "T_limit": -1})),
     r"validate\.scenarios\[0\]\.plant\.T_limit should be positive but is -1"),
    ("plant translational", patched(THRUST, ((*S, "plant"), {"type": "translational",
                                                              "mass": 1})),
     r"validate\.scenarios\[0\]\.plant: unknown key 'mass'"),
    ("plant rigid_body", patched(MOTOR, ((*S, "plant"), {"type": "rigid_body",
                                                          "input_bias": [0] * 4,
                                                          "thrust_bias": 0.1})),
     r"validate\.scenarios\[0\]\.plant: give input_bias or thrust_bias, not both"),
    ("plant rigid_body", patched(MOTOR, ((*S, "plant"), {"type": "rigid_body",
                                                          "input_bias": [0, 0]})),
     r"validate\.scenarios\[0\]\.plant\.input_bias has shape \(2,\) but should be \(4,\)"),
    ("plant type", patched(MOTOR, ((*S, "plant"), "rigid")),
     r"validate\.scenarios\[0\]\.plant should be one of model, translational, rigid_body but is "
     r"'rigid' \(did you mean 'rigid_body'\?\)"),
    ("plant type", patched(MOTOR, ((*S, "plant"), {"type": "rigidbody"})),
     r"validate\.scenarios\[0\]\.plant\.type should be one of .* \(did you mean 'rigid_body'\?\)"),
    # -- references, every type ------------------------------------------------------------------
    ("reference type", patched(VELOCITY, ((*S, "reference", "type"), "lissajou")),
     r"validate\.scenarios\[0\]\.reference\.type should be one of lissajous, setpoint, steps, "
     r"figure_eight, csv, log but is 'lissajou' \(did you mean 'lissajous'\?\)"),
    ("reference type", patched(VELOCITY, ((*S, "reference", "type"), DELETE)),
     r"validate\.scenarios\[0\]\.reference: needs a 'type' \(lissajous, setpoint"),
    ("reference lissajous", patched(VELOCITY, ((*S, "reference", "x"), [1, 2])),
     r"validate\.scenarios\[0\]\.reference\.x has shape \(2,\) but should be \(3,\)"),
    ("reference setpoint", patched(THRUST, ((*S, "reference", "position"), DELETE)),
     r"validate\.scenarios\[0\]\.reference: missing required key 'position'"),
    ("reference steps", patched(MOTOR, ((*S, "reference", "times"), [0, 0])),
     r"validate\.scenarios\[0\]\.reference\.times should be a non-empty increasing list but is "
     r"\[0\.0, 0\.0\]"),
    ("reference steps", patched(MOTOR, ((*S, "reference", "positions"), [[0, 0, 1]])),
     r"validate\.scenarios\[0\]\.reference\.positions has shape \(1, 3\) but should be \(2, 3\)"),
    ("reference figure_eight", patched(VELOCITY, ((*S, "reference"), {"type": "figure_eight",
                                                                       "amplitude": -1})),
     r"validate\.scenarios\[0\]\.reference\.amplitude should be positive but is -1"),
    ("reference csv", patched(VELOCITY, ((*S, "reference"), {"type": "csv"})),
     r"validate\.scenarios\[0\]\.reference: missing required key 'path'"),
    # -- initial states, every plant kind ------------------------------------------------------
    ("initial model", patched(VELOCITY, ((*S, "initial"), {"eta": [0, 0, 1]})),
     r"validate\.scenarios\[0\]\.initial\.eta has shape \(3,\) but should be \(4,\)"),
    ("initial model", patched(VELOCITY, ((*S, "initial"), {"position": [0, 0, 1]})),
     r"validate\.scenarios\[0\]\.initial: unknown key 'position'"),
    ("initial translational", patched(THRUST, ((*S, "initial"), {"velocity": [0, 0, 0]})),
     r"validate\.scenarios\[0\]\.initial: missing required key 'position'"),
    ("initial rigid_body", patched(MOTOR, ((*S, "initial"), {"yaw": 0, "yaw_deg": 0})),
     r"validate\.scenarios\[0\]\.initial: give yaw or yaw_deg, not both"),
    ("initial rigid_body", patched(MOTOR, ((*S, "initial"), {"attitude": [2, 0]})),
     r"validate\.scenarios\[0\]\.initial\.attitude should stay within \+-90 degrees"),
    # -- scenarios and the validate section ------------------------------------------------------
    ("scenario", patched(VELOCITY, ((*S, "duration_s"), -5)),
     r"validate\.scenarios\[0\]\.duration_s should be positive but is -5"),
    ("scenario", patched(VELOCITY, ((*S, "steady_after_s"), 6)),
     r"validate\.scenarios\[0\]\.steady_after_s = 6 is not before the end of the scenario "
     r"\(5 s\)"),
    ("scenario", patched(VELOCITY, ((*S, "name"), "a/b")),
     r"validate\.scenarios\[0\]\.name should be a name of 1-64 letters"),
    ("scenario", patched(VELOCITY, ((*S, "controllers"), [])),
     r"validate\.scenarios\[0\]\.controllers should be a non-empty list of names but is \[\]"),
    ("scenario", patched(VELOCITY, ((*S, "plants"), "model")),
     r"validate\.scenarios\[0\]: unknown key 'plants' \(did you mean 'plant'\?"),
    ("scenario", patched(VELOCITY, ((*S, "initial"), DELETE)),
     r"validate\.scenarios\[0\]: missing required key 'initial'"),
    ("scenario", patched(VELOCITY, (("validate", "scenarios"),
                                    [VELOCITY["validate"]["scenarios"][0]] * 2)),
     r"validate\.scenarios\[1\]\.name: scenario name 'liss' is used twice"),
    ("scenario", patched(VELOCITY, (("validate", "scenarios"),
                                    [VELOCITY["validate"]["scenarios"][0],
                                     {**VELOCITY["validate"]["scenarios"][0], "name": "Liss"}])),
     r"validate\.scenarios\[1\]\.name: scenario name 'Liss' is used twice \(also "
     r"scenarios\[0\] as 'liss'; names that differ only in case are one folder"),
    ("scenario", patched(VELOCITY, ((*S, "controllers"), ["kin", "dyn", "kin"])),
     r"validate\.scenarios\[0\]\.controllers\[2\]: 'kin' is listed twice \(also "
     r"controllers\[0\]\)$"),
    ("scenario", patched(VELOCITY, ((*S, "controllers"), ["kin", "kin", "dyn"])),
     r"validate\.scenarios\[0\]\.controllers\[1\]: 'kin' is listed twice \(also "
     r"controllers\[0\]\)$"),
    ("identify", patched(IDENT, (("identify", "logs"), ["bad.csv", "./bad.csv"])),
     r"identify\.logs\[1\]: /\S*/bad\.csv is the log of identify\.logs\[0\] again \(a log "
     r"given twice is fitted twice\)$"),
    ("identify", patched(IDENT, (("identify", "logs"), ["bad.csv", {"path": "bad.csv"}])),
     r"identify\.logs\[1\]: .* is the log of identify\.logs\[0\] again"),
    ("identify", patched(IDENT, (("identify", "validation_logs"), ["./bad.csv"])),
     r"identify\.validation_logs\[0\]: .* is the log of identify\.logs\[0\] again \(a "
     r"validation log must be one the fit does not see\)$"),
    ("validate", patched(VELOCITY, (("validate", "dt"), 0)),
     r"validate\.dt should be positive but is 0"),
    ("validate", patched(VELOCITY, (("validate", "dt"), 3)),
     r"validate\.dt should be at most 0\.1 \(s; the integration step of a flight-control "
     r"simulation\) but is 3"),
    ("validate", patched(VELOCITY, (("validate", "scenarios", 0, "duration_s"), 0.015)),
     r"validate\.scenarios\[0\]\.duration_s = 0\.015 is shorter than two steps of dt = 0\.01"),
    ("validate", patched(VELOCITY, (("validate", "dt"), 1e-5),
                         (("validate", "scenarios", 0, "duration_s"), 3600)),
     r"validate\.scenarios\[0\]: duration_s / dt = 3\.6e\+08 integration steps is more than "
     r"the 2e\+06 quadsyn simulates in one run"),
    ("validate", patched(VELOCITY, (("validate", "scenarios"), [])),
     r"validate\.scenarios should be a non-empty list of scenarios but is \[\]"),
    ("validate", patched(VELOCITY, (("validate", "step"), 0.01)),
     r"validate: unknown key 'step'"),
    # -- the top level -------------------------------------------------------------------------
    ("recipe", patched(VELOCITY, (("synthesise",), {})),
     r"recipe: unknown key 'synthesise' \(did you mean 'synthesize'\?"),
    ("recipe", patched(VELOCITY, (("vehicle",), {"dx": "a"})),
     r"vehicle\.dx should be a number but is 'a'"),
]


def _ids():
    seen: dict[str, int] = {}
    out = []
    for kind, _, _ in CASES:
        seen[kind] = seen.get(kind, 0) + 1
        out.append(f"{kind.replace(' ', '-')}-{seen[kind]}")
    return out


def write(tmp_path, doc, name="r.yaml"):
    (tmp_path / "model.yaml").write_text(MODEL)
    (tmp_path / "bad.csv").write_text("t,x,y\n0,1,2\n")
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


@pytest.mark.parametrize("kind,doc,pattern", CASES, ids=_ids())
def test_recipe_errors_exit_2_at_load_time(tmp_path, kind, doc, pattern):
    path = write(tmp_path, doc)
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"error: {path}: "), lines[0]
    assert re.search(pattern, lines[0]), lines[0]


@pytest.mark.parametrize("doc", [VELOCITY, THRUST, MOTOR], ids=["velocity", "thrust", "motor"])
def test_the_base_recipes_of_the_table_pass(tmp_path, doc):
    path = write(tmp_path, doc)
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 0, result.stderr
    n_c, n_s = len(doc["synthesize"]["controllers"]), len(doc["validate"]["scenarios"])
    assert result.stdout.strip() == f"{path}: ok ({n_c} controllers, {n_s} scenarios)"


def test_loaded_specs_hold_the_parsed_values(tmp_path):
    from quadsyn.recipe import load_recipe
    r = load_recipe(write(tmp_path, MOTOR))
    s = r.validate.scenarios[0]
    assert s.plant_kind == "rigid_body" and s.key == "validate.scenarios[0]"
    assert s.steady_after_s == 1.0                       # a third of 3 s
    x0 = s.initial.state()
    assert x0[9:12].tolist() == [0, 0, 0] and x0[5] == pytest.approx(0.17453292519943295)  # 10 deg
    p, _, _ = s.reference.make().eval(1.5)
    assert p.tolist() == [1, 0, 1, 0]
    nmpc = load_recipe(write(tmp_path, VELOCITY)).controller("nmpc").spec
    assert nmpc.period_s == 0.05 and nmpc.time_budget_s == 0.05          # 1 s / 20 steps
    assert nmpc.Q_terminal.tolist() == [1, 1, 1, 1] and nmpc.lyapunov.rho == 0.0


VALIDATE_ONLY_ERRORS = [
    ("validate", (("validate", "dt"), -1), r"validate\.dt should be positive"),
    ("scenario", ((*S, "controllers"), ["kin", "nope"]), r"'nope' is not a controller"),
    ("plant", ((*S, "plant"), {"type": "model", "path": "nope.yaml"}),
     r"validate\.scenarios\[0\]\.plant\.path: file .*nope\.yaml does not exist"),
    ("reference", ((*S, "reference", "type"), "lissajou"), r"did you mean 'lissajous'"),
    ("initial", ((*S, "initial", "eta"), [0, 0]), r"initial\.eta has shape \(2,\)"),
]


@pytest.mark.parametrize("kind,change,pattern", VALIDATE_ONLY_ERRORS,
                         ids=[c[0] for c in VALIDATE_ONLY_ERRORS])
def test_a_validate_error_stops_run_before_any_artifact(tmp_path, kind, change, pattern):
    """``quadsyn run`` on a recipe whose only error is in its validate section: exit 2 and no
    run folder (identify and synthesize would have run first if the error surfaced late)."""
    doc = yaml.safe_load((ROOT / "recipes" / "quickstart.yaml").read_text())
    doc["identify"]["logs"] = [str(ROOT / "data" / "quickstart_flight.csv")]
    path = write(tmp_path, patched(doc, change))
    code, out, err = run_cli("run", path, cwd=tmp_path)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and re.search(pattern, err), err
    assert not (tmp_path / "runs").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv", "model.yaml", "r.yaml"]


def test_delay_max_s_is_bounded(tmp_path):
    """identify.delay_max_s: 1e9 allocated a delay grid of 5e10 candidates (MemoryError)."""
    path = write(tmp_path, {"name": "a", "identify": {"logs": ["bad.csv"], "delay_max_s": 1e9}})
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2
    assert re.search(r"identify\.delay_max_s should be at most 10 \(s; the delay search grid "
                     r"and the predictor's history grow with it\) but is 1e\+09", result.stderr)
