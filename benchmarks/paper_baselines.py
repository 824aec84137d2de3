"""The paper's Table 2 and Table 7 scenarios on the model identified from the real M100 Test2.

    python benchmarks/paper_baselines.py

Identifies the model from ../shared/data/m100/Test2.mat with the default settings, then flies
recipes/paper_table2.yaml and recipes/paper_table7.yaml on it (kinematic and dynamic
compensation, with and without delay compensation) and prints full-run RMSE and steady-state
maximum error per axis next to the paper's steady-state bounds.
"""

import json
import tempfile
import warnings
from dataclasses import replace
from pathlib import Path

from quadsyn.logs.flightlog import DataWarning
from quadsyn.recipe import load_recipe
from quadsyn.stages.identify import run_identify
from quadsyn.stages.synthesize import run_synthesize
from quadsyn.stages.validate import run_validate

ROOT = Path(__file__).resolve().parents[1]
TEST2 = ROOT.parent / "shared" / "data" / "m100" / "Test2.mat"
PAPER = "paper steady-state bounds: kinematic x < 0.6 m, y < 1 m; dynamic x < 0.3 m, y < 0.5 m"


def main():
    warnings.simplefilter("ignore", DataWarning)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = load_recipe(ROOT / "recipes" / "paper_table2.yaml")
        run_identify(base, [TEST2], tmp / "identify")
        model = tmp / "identify" / "model.yaml"
        for name in ("paper_table2", "paper_table7"):
            recipe = replace(load_recipe(ROOT / "recipes" / f"{name}.yaml"), model=model)
            run_synthesize(recipe, model, tmp / name / "synthesize")
            run_validate(recipe, tmp / name / "synthesize", tmp / name / "validate")
            m = json.loads((tmp / name / "validate" / "metrics.json").read_text())
            for scen, entry in m["scenarios"].items():
                print(f"\n{scen} (model from Test2; "
                      f"steady state from {entry['steady_after_s']:g} s)")
                print(f"{'controller':<14}{'RMSE x':>8}{'y':>7}{'z':>7}{'pos':>7}   "
                      f"{'steady max x':>12}{'y':>7}{'z':>7}{'settle s':>9}{'step ms':>9}")
                for c, v in entry["controllers"].items():
                    r, s = v["rmse"], v["steady_max_abs_error"]
                    st = v["settling_time_s"]
                    print(f"{c:<14}{r['x']:>8.3f}{r['y']:>7.3f}{r['z']:>7.3f}{r['position']:>7.3f}"
                          f"   {s['x']:>12.3f}{s['y']:>7.3f}{s['z']:>7.3f}"
                          f"{(f'{st:.1f}' if st is not None else '-'):>9}"
                          f"{v['step_time_ms']['median']:>9.4f}")
        print("\n" + PAPER)


if __name__ == "__main__":
    main()
