"""Free-run accuracy and speed of identification on the real DJI M100 flights.

    python benchmarks/m100_identification.py

Trains with the default settings and prints validation RMSE per axis against the authors'
published model (its free-run RMSE on Test4: 0.146, 0.096, 0.081, 0.046); then Test2 -> Test4
for the paper's structure, structure second_order and the ARX(2, 2) and response = command
baselines of the same run; the closed-loop flight -> Test4 with and without estimator
instrumental; and the time taken to identify from all four flights against identifying from
one (same run). Why second_order does not beat ARX(2, 2): benchmarks/second_order_investigation.py.
"""

import time
import warnings
from pathlib import Path

import numpy as np

from quadsyn.identify.baselines import baselines
from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.identify.freerun import pooled_metrics
from quadsyn.logs.flightlog import DataWarning
from quadsyn.logs.readers import read_entry, read_log
from quadsyn.recipe import load_recipe

M100 = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "m100"
AUTHORS = np.array([0.146, 0.096, 0.081, 0.046])


def main():
    warnings.simplefilter("ignore", DataWarning)
    logs = {n: read_log(M100 / f"{n}.mat") for n in ("Test1", "Test2", "Test3", "Test4")}
    cases = [(["Test2"], ["Test4"]), (["Test1", "Test2", "Test3"], ["Test4"]),
             (["Test2"], ["Test1"]), (["Test2"], ["Test3"])]
    print(f"{'train':<20}{'validate':<9}{'u_l':>8}{'u_m':>8}{'u_n':>8}{'omega':>8}{'mean':>8}"
          f"{'vs authors':>12}")
    for train, val in cases:
        r = identify([logs[n] for n in train], IdentifyOptions())
        m, _ = pooled_metrics(r.model, [logs[n] for n in val])
        rmse = np.array(list(m["rmse"].values()))
        rel = f"{100 * (rmse.mean() / AUTHORS.mean() - 1):+.1f} %" if val == ["Test4"] else ""
        print(f"{'+'.join(train):<20}{'+'.join(val):<9}" + "".join(f"{v:8.4f}" for v in rmse)
              + f"{rmse.mean():8.4f}{rel:>12}")
        if train == ["Test2"] and val == ["Test4"]:
            print(f"{'':29}" + "".join(f"{v:8.3f}" for v in rmse / AUTHORS) + "   (ratio per axis)")
            print(f"{'':29}delays [s] " + " ".join(f"{d:.3f}" for d in r.model.delay_s))
    print(f"\nTest2 -> Test4 free-run RMSE{'':9}{'u_l':>8}{'u_m':>8}{'u_n':>8}{'omega':>8}"
          f"{'mean':>8}")
    rows = {}
    for structure in ("diagonal", "second_order"):
        r = identify([logs["Test2"]], IdentifyOptions(structure=structure))
        m, _ = pooled_metrics(r.model, [logs["Test4"]])
        rows[f"structure {structure}"] = np.array(list(m["rmse"].values()))
    b = baselines([logs["Test2"]], [logs["Test4"]])
    rows["ARX(2, 2)"] = np.array(list(b["arx22"]["validation"]["rmse"].values()))
    rows["response = command"] = np.array(list(b["command"]["validation"]["rmse"].values()))
    for name, v in rows.items():
        print(f"{name:<36}" + "".join(f"{x:8.4f}" for x in v) + f"{v.mean():8.4f}")
    closed_loop(logs["Test4"])
    tic = time.perf_counter()
    identify([logs["Test2"]], IdentifyOptions())
    one = time.perf_counter() - tic
    tic = time.perf_counter()
    identify(list(logs.values()), IdentifyOptions())
    four = time.perf_counter() - tic
    print(f"identify from Test2: {one:.2f} s; from all four flights: {four:.2f} s "
          f"(ratio {four / one:.1f})")


def closed_loop(test4):
    """The closed-loop flight (recipes/m100_closed_loop.yaml) -> Test4, with and without IV."""
    recipe = load_recipe(Path(__file__).resolve().parents[1] / "recipes" / "m100_closed_loop.yaml")
    log = read_entry(recipe.identify.log_entries[0])
    print(f"\nclosed-loop flight -> Test4{'':10}{'u_l':>8}{'u_m':>8}{'u_n':>8}{'omega':>8}"
          f"{'mean':>8}")
    for est in ("least_squares", "instrumental"):
        r = identify([log], IdentifyOptions(estimator=est))
        m, _ = pooled_metrics(r.model, [test4])
        rmse = np.array(list(m["rmse"].values()))
        print(f"{'estimator ' + est + ', RMSE':<36}" + "".join(f"{v:8.4f}" for v in rmse)
              + f"{rmse.mean():8.4f}")
        print(f"{'  delays [s]':<36}" + "".join(f"{v:8.3f}" for v in r.model.delay_s))


if __name__ == "__main__":
    main()
