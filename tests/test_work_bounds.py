"""Every amount of work a recipe or the command line asks for is bounded when it is loaded,
naming the key (issue 20, item 5): sweep draws, flights, scenarios, controllers."""

import copy

import pytest
import yaml
from helpers import run_cli

# the stated bounds (quadsyn.scenario, quadsyn.recipe)
MAX_RUNS, MAX_FLIGHTS, MAX_SCENARIOS, MAX_SCENARIO_CONTROLLERS, MAX_CONTROLLERS = \
    10_000, 100_000, 100, 50, 100

MODEL = {"kind": "velocity", "structure": "diagonal",
         "params": {f"p{i}": (1.0 if i in (1, 3, 5, 8, 9, 11, 13, 18) else 0.0)
                    for i in range(1, 19)},
         "delay_s": {"u_l": 0.0, "u_m": 0.0, "u_n": 0.0, "omega": 0.0},
         "point_of_interest": {"dx": 0.0, "dy": 0.0}}
SCENARIO = {"name": "s", "duration_s": 2, "plant": "model",
            "reference": {"type": "setpoint", "position": [0, 0, 1], "yaw": 0},
            "initial": {"eta": [0, 0, 1, 0]}, "controllers": ["kin"]}
BASE = {"name": "bounds", "model": "model.yaml",
        "synthesize": {"controllers": [{"name": "kin", "type": "kinematic",
                                        "K1": [1, 1, 1, 1], "K2": [1, 1, 1, 1]}]},
        "validate": {"scenarios": [SCENARIO]}}


def _write(tmp_path, doc):
    (tmp_path / "model.yaml").write_text(yaml.safe_dump(MODEL))
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(doc))
    return tmp_path / "r.yaml"


def _kin(n):
    return [{"name": f"k{i}", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [1, 1, 1, 1]}
            for i in range(n)]


def test_the_base_recipe_passes(tmp_path):
    code, out, err = run_cli("check", _write(tmp_path, BASE))
    assert code == 0, err


def _doc(change):
    doc = copy.deepcopy(BASE)
    change(doc)
    return doc


def _sweep(runs):
    return lambda d: d["validate"].update(sweep={"runs": runs})


def _ctrls_in_scenario(d):
    d["synthesize"]["controllers"] = _kin(MAX_SCENARIO_CONTROLLERS + 1)
    d["validate"]["scenarios"][0]["controllers"] = [
        f"k{i}" for i in range(MAX_SCENARIO_CONTROLLERS + 1)]


def _flights(d):
    d["synthesize"]["controllers"] = _kin(MAX_SCENARIO_CONTROLLERS)
    d["validate"]["scenarios"] = [
        {**SCENARIO, "name": f"s{j}", "controllers": [f"k{i}" for i in
                                                       range(MAX_SCENARIO_CONTROLLERS)]}
        for j in range(3)]
    d["validate"]["sweep"] = {"runs": MAX_FLIGHTS // (2 * MAX_SCENARIO_CONTROLLERS)}


CASES = [
    ("sweep-runs-1e21", _sweep(10 ** 21), r"validate\.sweep\.runs should be at most 10000 "
                                          r"\(draws per scenario x controller\)"),
    ("sweep-runs-100000", _sweep(100_000), r"validate\.sweep\.runs should be at most 10000"),
    ("scenario-controllers", _ctrls_in_scenario,
     rf"validate\.scenarios\[0\]\.controllers has {MAX_SCENARIO_CONTROLLERS + 1} names, more "
     rf"than {MAX_SCENARIO_CONTROLLERS}"),
    ("recipe-controllers", lambda d: d["synthesize"].update(controllers=_kin(
        MAX_CONTROLLERS + 1)), rf"synthesize\.controllers has {MAX_CONTROLLERS + 1} entries, "
                               rf"more than the {MAX_CONTROLLERS}"),
    ("scenarios", lambda d: d["validate"].update(scenarios=[
        {**SCENARIO, "name": f"s{j}"} for j in range(MAX_SCENARIOS + 1)]),
     rf"validate\.scenarios has {MAX_SCENARIOS + 1} scenarios, more than the {MAX_SCENARIOS}"),
    ("flights", _flights, r"validate\.sweep\.runs: 150 scenario x controller pairs x 1,000 "
                          r"draws is 150,000 flights, more than the 100,000"),
]


@pytest.mark.parametrize("change,pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_work_beyond_a_bound_is_refused_at_load_naming_the_key(tmp_path, change, pattern):
    import re
    code, out, err = run_cli("check", _write(tmp_path, _doc(change)))
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and re.search(pattern, err), err


@pytest.mark.parametrize("command", ["validate", "run"])
def test_runs_on_the_command_line_is_bounded_before_any_stage(tmp_path, command):
    r = _write(tmp_path, BASE)
    code, out, err = run_cli(command, r, "--runs", "1000000000", "--out", tmp_path / "o")
    assert code == 2, err
    assert f"--runs should be at most {MAX_RUNS:,} (draws per scenario x controller) but is " \
           "1,000,000,000" in err, err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "o").exists()
