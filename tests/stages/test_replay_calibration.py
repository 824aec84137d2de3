"""The M100 replay band discriminates (issue 18): the real flight falls outside it when the band
is built with the disturbance and sensing off, without the sensing errors, or with the paper's
printed law in place of the recovered one. (Zeroed or doubled plant delays do not move x, y, z
out of the band: benchmarks/README.md.) The recipe flies both laws; the variants reuse its
synthesized controllers. 16 draws (seeded, so deterministic); ``benchmarks/
replay_calibration.py`` gives the table at 100 draws."""

import copy
import json

import pytest
import yaml
from helpers import ROOT, needs_m100, run_cli

pytestmark = needs_m100
RUNS = 16
VARIANTS = {"neither": {"disturbance": "none", "sensing": "none"},
            "no sensing": {"sensing": "none"}}


def _recipe(variant: dict) -> dict:
    src = ROOT / "recipes" / "m100_replay.yaml"
    r = yaml.safe_load(src.read_text())
    base = src.parent
    r["identify"]["logs"] = [str((base / p).resolve()) for p in r["identify"]["logs"]]
    r["identify"]["validation_logs"] = [str((base / p).resolve())
                                        for p in r["identify"]["validation_logs"]]
    for c in r["synthesize"]["controllers"]:
        if "log" in c:
            c["log"]["path"] = str((base / c["log"]["path"]).resolve())
    r["validate"]["sweep"] = {"runs": RUNS, "seed": 0}
    for s in r["validate"]["scenarios"]:
        s["reference"]["path"] = str((base / s["reference"]["path"]).resolve())
        s["plant"].update(copy.deepcopy(variant))
    return r


@pytest.fixture(scope="module")
def bands(tmp_path_factory):
    """{variant: metrics.json calibration of the scenario} for the shipped plant and each
    variant (validate on the shipped run's controllers)."""
    work = tmp_path_factory.mktemp("replay")
    out = {}
    for i, (name, v) in enumerate({"shipped": {}, **VARIANTS}.items()):
        path = work / f"r{i}.yaml"
        path.write_text(yaml.safe_dump(_recipe(v), sort_keys=False))
        if i == 0:
            code, _, err = run_cli("--quiet", "run", path, "--out", work / "run0")
        else:
            code, _, err = run_cli("--quiet", "validate", path, "--controllers",
                                   work / "run0" / "synthesize", "--out", work / f"v{i}")
        assert code == 0, err
        folder = work / "run0" / "validate" if i == 0 else work / f"v{i}"
        m = json.loads((folder / "metrics.json").read_text())
        out[name] = m["scenarios"]["replay-exp1"]["calibration"]
        if i == 0:
            out["law_agreement"] = m["scenarios"]["replay-exp1"]["law_agreement"]
            out["report"] = (folder / "report.html").read_text()
            out["stderr"] = err
    return out


def _outside(cal: dict) -> list:
    return [a for a, c in cal["axes"].items() if not c["where"].startswith("inside")]


def test_band_is_of_the_logged_pose_and_holds_the_flight(bands):
    cal = bands["shipped"]["flown"]
    assert cal["metric"] == "logged_steady_rmse" and cal["draws"] == RUNS
    assert set(cal["axes"]) == {"x", "y", "z", "psi"}
    for c in cal["axes"].values():
        assert c["p5"] <= c["p50"] <= c["p95"] and c["sharpness"] == c["p95"] / c["p5"]
    assert {"x", "y", "z"} <= {a for a, c in cal["axes"].items()
                               if c["where"].startswith("inside")}


def test_the_replay_says_which_law_was_flown(bands):
    # on the logged states the recovered law gives the logged vref (single-precision storage);
    # the printed law (K2 = [2, 2, 2, 10], C mu damping, delay prediction) does not
    agree = bands["law_agreement"]
    assert agree["flown"]["agrees"] and agree["flown"]["worst_p99_ratio"] < 1e-3
    assert not agree["dyn"]["agrees"] and agree["dyn"]["worst_p99_ratio"] > 0.05
    assert "controller 'dyn' does not fly the law of" in bands["stderr"]
    assert "controller 'flown'" not in bands["stderr"]
    assert "dyn does not fly the law that was flown" in bands["report"]


def test_printed_law_band_misses_the_flight(bands):
    assert {"x", "z"} <= set(_outside(bands["shipped"]["dyn"]))


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_wrong_plant_band_misses_the_flight(bands, variant):
    """Both variants lack what makes the flight's x, y and z errors: all three fall above."""
    cal = bands[variant]["flown"]
    assert {"x", "y", "z"} <= set(_outside(cal)), cal
    assert all(cal["axes"][a]["where"] == "above p95" for a in ("x", "y", "z"))
