"""A small Monte Carlo sweep on a local Dask cluster.

    python examples/dask_sweep.py [OUT_DIR]

Identify the model from the log in data/, then fly a kinematic controller on that model with
its parameters and delays drawn from their identified standard errors, 4 draws spread over two
Dask workers. Artifacts go to OUT_DIR (default: a temporary folder).
"""

import logging
import sys
import tempfile
from pathlib import Path

import yaml
from distributed import LocalCluster

import quadsyn

ROOT = Path(__file__).resolve().parent.parent
RUNS = 4


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    quadsyn.identify_model(ROOT / "data" / "quickstart_flight.csv", out=out / "identify",
                     refine="none")
    recipe = {
        "name": "dask-sweep",
        "model": "identify/model.yaml",          # relative to the recipe's folder
        "synthesize": {"controllers": [
            {"name": "kin", "type": "kinematic", "K1": [1, 1, 1, 1], "K2": [2, 2, 2, 10]}]},
        "validate": {"dt": 0.01, "sweep": {"runs": RUNS, "seed": 0}, "scenarios": [
            {"name": "hover-step", "duration_s": 8,
             "reference": {"type": "setpoint", "position": [1, 1, 1.5], "yaw": 0},
             "initial": {"eta": [0, 0, 1, 0], "mu": [0, 0, 0, 0]},
             "plant": {"type": "model", "mismatch": {"from": "stderr", "scale": 1}},
             "controllers": ["kin"]}]},
    }
    path = out / "sweep.yaml"
    path.write_text(yaml.safe_dump(recipe, sort_keys=False))
    quadsyn.synthesize(path, out=out / "synthesize")

    # Each draw is a task the workers run; any Dask scheduler address works here.
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster:
        folder, metrics = quadsyn.validate(path, out=out / "validate", runs=RUNS,
                                           backend="dask", scheduler=cluster.scheduler_address)

    sweep = metrics["scenarios"]["hover-step"]["controllers"]["kin"]["sweep"]
    print(f"{sweep['runs']} draws, {sweep['failed']} failed (seed {sweep['seed']})")
    print(f"{'axis':<10}{'p5':>10}{'p50':>10}{'p95':>10}")
    for axis, q in sweep["rmse"].items():
        print(f"{axis:<10}{q['p5']:10.4f}{q['p50']:10.4f}{q['p95']:10.4f}")
    print(f"draws: {folder / 'draws.csv'}")


if __name__ == "__main__":                  # Dask workers are processes that import this file
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
