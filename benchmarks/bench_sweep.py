"""Wall time of one Monte Carlo sweep on the three backends, and whether they agree.

    python benchmarks/bench_sweep.py [--runs 20] [--duration 30] [--workers 2]

The sweep: the paper's Table 7 trajectory from (2, 0, 1, 0) on the M100-class rigid body behind
its velocity loop, 6 m/s wind with Dryden gusts, noisy measurements through a Kalman filter and
10 % loop jitter; the kinematic and dynamic-compensation controllers synthesized on the model
identified from the quickstart log. The same sweep (its draws in batches,
:mod:`quadsyn.stages.fly_batch`) runs in this process (``serial``), on a process pool
(``local``) and on a dask.distributed LocalCluster (``dask``); the script prints each wall
time, its ratio to the serial one, and whether the draws tables are identical.
``sweep_cost.py`` measures the batches against the draws flown one at a time.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]

RECIPE = """
name: bench-sweep
identify:
  logs: [{log}]
  holdout: 0.25
synthesize:
  controllers:
    - {{name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}}
    - {{name: dyn, type: dynamic_compensation, kinematic: kin, K3: [1, 1, 1, 1],
       K4: [1, 1, 1, 1]}}
validate:
  dt: 0.01
  scenarios:
    - name: table7-wind
      duration_s: {duration}
      reference: {{type: lissajous, x: [3, 0.16, 3], y: [3, 0.32, 0], z: [1.5, 0.2, 8]}}
      initial: {{eta: [2, 0, 1, 0]}}
      plant:
        type: rigid_body
        interface: velocity
        wind: {{mean_mps: [6], direction_deg: 30, height_m: 8}}
        sensors: {{position_std_m: 0.05, yaw_std_rad: 0.01, velocity_std_mps: 0.05,
                  estimator: kalman}}
        period_jitter: 0.1
      controllers: [kin, dyn]
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    from quadsyn.recipe import load_recipe
    from quadsyn.sim.sweep import DrawPool
    from quadsyn.stages.identify import run_identify
    from quadsyn.stages.synthesize import run_synthesize
    from quadsyn.stages.validate import load_controllers, run_sweep
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        path = tmp / "bench.yaml"
        path.write_text(RECIPE.format(log=ROOT / "data" / "quickstart_flight.csv",
                                      duration=args.duration))
        recipe = load_recipe(path)
        run_identify(recipe, None, tmp / "identify")
        run_synthesize(recipe, tmp / "identify" / "model.yaml", tmp / "synthesize")
        n = args.runs * 2
        print(f"sweep: {args.runs} draws x 2 controllers = {n} runs of {args.duration:g} s "
              f"on the rigid body behind its velocity loop; {args.workers} workers")
        arts = load_controllers(recipe, tmp / "synthesize", None)
        tables, times = {}, {}
        for backend in ("serial", "local", "dask"):
            with DrawPool(backend, workers=args.workers) as pool:
                tic = time.perf_counter()
                tables[backend], _ = run_sweep(recipe, arts, args.runs, args.seed, pool)
                times[backend] = time.perf_counter() - tic
        base = times["serial"]
        print(f"{'backend':8s} {'wall [s]':>9s} {'vs serial':>10s} {'per run [s]':>12s}  "
              "identical to serial")
        for backend, t in times.items():
            same = tables[backend].equals(tables["serial"])
            print(f"{backend:8s} {t:9.1f} {t / base:10.2f} {t / n:12.2f}  {same}")
        pd.testing.assert_frame_equal(tables["local"], tables["dask"])
        print("local and dask draws tables: identical")


if __name__ == "__main__":
    main()
