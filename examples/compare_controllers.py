"""Synthesize two controllers, fly them, print the RMSE per axis of each.

    python examples/compare_controllers.py [OUT_DIR]

The recipe is built here as a dict (the keys of recipes/*.yaml): identify the model from the
log in data/, synthesize the paper's kinematic and dynamic-compensation controllers, and fly
both on a short Lissajous (from its first point) on the identified model. Artifacts go to
OUT_DIR (default: a temporary folder), never into the repository.
"""

import sys
import tempfile
from pathlib import Path

import yaml

import quadsyn

ROOT = Path(__file__).resolve().parent.parent
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
out.mkdir(parents=True, exist_ok=True)

lissajous = {"type": "lissajous", "x": [3, 0.4, 3], "y": [3, 0.8, 0], "z": [1.5, 0.2, 8],
             "psi": 0}
recipe = {
    "name": "compare",
    "identify": {"logs": [str(ROOT / "data" / "quickstart_flight.csv")], "refine": "none"},
    "synthesize": {"controllers": [
        {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]},
        {"name": "dyn", "type": "dynamic_compensation", "kinematic": "kin",
         "K3": [1, 1, 1, 1], "K4": [1, 1, 1, 1]}]},
    "validate": {"dt": 0.01, "scenarios": [
        {"name": "lissajous", "duration_s": 15, "reference": lissajous,
         "initial": {"eta": [3, 0, 8, 0], "mu": [0, 0, 0, 0]}, "plant": "model",
         "controllers": ["kin", "dyn"]}]},
}
path = out / "compare.yaml"
path.write_text(yaml.safe_dump(recipe, sort_keys=False))

# identify -> synthesize -> validate, as `quadsyn run compare.yaml --out OUT_DIR/run`.
run = quadsyn.run(path, out=out / "run")
metrics = quadsyn.read_metrics(run)          # the run folder's validate/metrics.json

# RMSE per axis over the whole flight [m, rad], and of the position once the transient is
# over (steady_rmse: from steady_after_s, by default a third of the duration, to the end).
axes = ("x", "y", "z", "psi", "position")
print(f"{'scenario':<12}{'controller':<12}" + "".join(f"{a:>10}" for a in axes)
      + f"{'steady':>10}")
for scenario, entry in metrics["scenarios"].items():
    for name, m in entry["controllers"].items():
        print(f"{scenario:<12}{name:<12}" + "".join(f"{m['rmse'][a]:10.4f}" for a in axes)
              + f"{m['steady_rmse']['position']:10.4f}")

# A synthesized controller is a callable u = ctrl(t, x, ref), ready to fly in your own loop.
ctrl = quadsyn.read_controller(run / "synthesize" / "dyn.yaml")
print(f"controller {ctrl.name}: level {ctrl.level}, period {ctrl.period:.4f} s")
print(f"report: {run / 'validate' / 'report.html'}")
