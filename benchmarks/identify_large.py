"""Identify on the largest logs the bounds admit: time and peak memory from 10 k to 1 M rows.

    python benchmarks/identify_large.py [--rows 10000 100000 1000000]

Writes, in a temporary folder, a 100 Hz flight of the paper's model (quadsyn.synthetic: open
loop on square-wave commands, velocity noise) at each size and runs the whole identify stage on it
(:func:`quadsyn.identify_model`: read, delay search, filtered least squares, output-error
refinement, standard errors, free-run validation on the held-out quarter, baselines,
disturbance model, report), each size in its own process so that its peak resident memory
(``ru_maxrss``) is its own. The baseline is the smallest size in the same run: the table gives
each size's time per row against it (1.0: linear scaling).
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

RATE_HZ = 100.0

CHILD = f"RATE_HZ = {RATE_HZ}\n" + r"""
import json, resource, sys, time, warnings
import quadsyn
from quadsyn.synthetic import synthetic_flight, to_csv_frame
path, rows = sys.argv[1], int(sys.argv[2])
# the paper's model flown open loop on square-wave commands (quadsyn.synthetic), with velocity
# noise, at 100 Hz for rows / 100 seconds
to_csv_frame(synthetic_flight(rows / RATE_HZ, RATE_HZ, seed=1, noise=(0.02, 0.01))).to_csv(
    path, index=False)
t0 = time.perf_counter()
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    fit = quadsyn.identify_model(path)
took = time.perf_counter() - t0
print(json.dumps({"rows": rows, "s": took, "peak_mb": resource.getrusage(
    resource.RUSAGE_SELF).ru_maxrss / 1024, "rmse_u_l": fit.metrics["validation"]["rmse"]["u_l"]}))
"""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rows", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    args = ap.parse_args()
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for rows in sorted(args.rows):
            p = subprocess.run([sys.executable, "-c", CHILD, str(Path(tmp) / f"{rows}.csv"),
                                str(rows)], capture_output=True, text=True)
            if p.returncode != 0:
                print(f"{rows:>9,} rows: failed: {p.stderr.strip().splitlines()[-1]}")
                continue
            out.append(json.loads(p.stdout.strip().splitlines()[-1]))
    if not out:
        return
    base = out[0]["s"] / out[0]["rows"]
    print(f"{'rows':>10} {'identify [s]':>13} {'peak RSS [MB]':>14} {'per row vs smallest':>20}")
    for r in out:
        print(f"{r['rows']:>10,} {r['s']:>13.1f} {r['peak_mb']:>14.0f} "
              f"{r['s'] / r['rows'] / base:>20.2f}")


if __name__ == "__main__":
    main()
