"""Names map one-to-one to files (issue 20, item 8): every scenario x controller has its own
trace, ``traces/<scenario>/<controller>.csv``; ``quadsyn report`` reads them back (and the flat
``<scenario>__<controller>.csv`` of a run validated before, where those names are distinct)."""

import shutil
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from quadsyn.cli import app
from quadsyn.report.rebuild import load_run

MODEL = Path(__file__).resolve().parents[1] / "hostile" / "corpus" / "_shared" / "model.yaml"
KIN = "type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]"


def scenario(name, controllers, x0):
    return (f"    - name: {name}\n      duration_s: 0.5\n"
            "      reference: {type: setpoint, position: [0, 0, 1], yaw: 0}\n"
            f"      initial: {{eta: [{x0}, 0, 1, 0], mu: [0, 0, 0, 0]}}\n"
            f"      controllers: [{controllers}]\n")


FAST = KIN.replace("[2, 2, 2", "[5, 5, 5")
RECIPE = ("name: names\nmodel: model.yaml\nsynthesize:\n  controllers:\n"
          f"    - {{name: kin, {KIN}}}\n    - {{name: x__kin, {FAST}}}\n"
          "validate:\n  scenarios:\n" + scenario("s", "x__kin", 0.5)
          + scenario("s__x", "kin", -0.5))


def _run(tmp_path):
    shutil.copy(MODEL, tmp_path / "model.yaml")
    (tmp_path / "r.yaml").write_text(RECIPE)
    res = CliRunner().invoke(app, ["-q", "run", str(tmp_path / "r.yaml"), "--out",
                                   str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    return tmp_path / "out" / "validate"


def test_colliding_flat_names_get_a_trace_each(tmp_path):
    validate = _run(tmp_path)
    traces = sorted(str(p.relative_to(validate / "traces"))
                    for p in (validate / "traces").rglob("*.csv"))
    assert traces == ["s/x__kin.csv", "s__x/kin.csv"]
    a = pd.read_csv(validate / "traces" / "s" / "x__kin.csv")
    b = pd.read_csv(validate / "traces" / "s__x" / "kin.csv")
    assert a["x"].iloc[0] > 0 > b["x"].iloc[0]          # each run its own flight
    _, _, artifacts, loaded = load_run(validate.parent)
    assert set(loaded) == {("s", "x__kin"), ("s__x", "kin")} and set(artifacts) == {"kin",
                                                                                       "x__kin"}
    assert loaded[("s", "x__kin")].equals(a) and loaded[("s__x", "kin")].equals(b)


def test_report_reads_the_flat_layout_of_an_earlier_run(tmp_path):
    validate = _run(tmp_path)
    # the layout before is read only where no two pairs flatten to one name
    flat = validate / "traces"
    csv = flat / "s" / "x__kin.csv"
    shutil.move(csv, flat / "s__x__kin.csv")
    shutil.rmtree(flat / "s")
    shutil.rmtree(flat / "s__x")
    import json

    import pytest

    from quadsyn.errors import RecipeError
    with pytest.raises(RecipeError, match=r"traces/s/x__kin\.csv: is missing"):
        load_run(validate.parent)              # s x x__kin and s__x x kin: one flat name
    metrics = json.loads((validate / "metrics.json").read_text())
    del metrics["scenarios"]["s__x"]
    (validate / "metrics.json").write_text(json.dumps(metrics))
    _, _, _, loaded = load_run(validate.parent)
    assert set(loaded) == {("s", "x__kin")}
