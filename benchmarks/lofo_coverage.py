"""Leave-one-flight-out calibration of the free-run velocity error band (issue 18, point 3).

For each open-loop M100 flight (Test1-4) held out in turn, the velocity model and its
disturbance are identified from the other three; the held-out flight's commands are then flown
through the model ``--draws`` times, each draw with the identified input disturbance (and, for
``spectral``, the identified velocity noise), and the free-run RMSE of each draw against the
noise-free free run is a draw of the predicted error. The flown value is the free-run RMSE of
the model against the measured velocity. Printed: per flight and axis the band p5 / p50 / p95,
the flown value, where it falls, the sharpness p95 / p5, and the coverage of the p5-p95 band
over the 16 cases, for the one-step-error Gauss-Markov model (``gauss_markov``, before) and the
spectral model (``spectral``) side by side; seeds 0 and 1 for the seed sensitivity.

    python benchmarks/lofo_coverage.py [--draws 100] [--data ../shared/data]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
import warnings
from pathlib import Path

import numpy as np

from quadsyn.identify.disturbance import gauss_markov
from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.identify.freerun import free_run
from quadsyn.identify.spectral import spectral_blocks
from quadsyn.logs.readers import read_log
from quadsyn.models.velocity import AXES
from quadsyn.sim.perturbations import disturbance_samples


def band_draws(model, log, block, vel_std, draws: int, seed: int) -> np.ndarray:
    """(draws, 4) free-run RMSE of the disturbed model against the undisturbed one."""
    base = free_run(model, log)
    h = float(np.median(np.diff(log.t)))
    out = np.empty((draws, 4))
    for i in range(draws):
        rng = np.random.default_rng([seed, i])
        d = disturbance_samples(block, log.n, h, rng)
        sim = free_run(model, dataclasses.replace(log, mu_ref=log.mu_ref + d))
        noise = vel_std * rng.standard_normal((log.n, 4))
        out[i] = np.sqrt(np.mean((sim + noise - base) ** 2, axis=0))
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--draws", type=int, default=100)
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[2] / "shared/data"))
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    logs = [read_log(Path(args.data) / "m100" / f"Test{i}.mat") for i in (1, 2, 3, 4)]
    tic = time.perf_counter()
    rows, cover = [], {}
    for k, held in enumerate(logs):
        train = [g for j, g in enumerate(logs) if j != k]
        model = identify(train, IdentifyOptions()).model
        flown = np.sqrt(np.mean((held.mu - free_run(model, held)) ** 2, axis=0))
        spec_d, sens = spectral_blocks(model, train)
        models = {"gauss_markov": (gauss_markov(model, train), np.zeros(4)),
                  "spectral": (spec_d, np.array([sens["velocity_std"][a] for a in AXES]))}
        for name, (block, vstd) in models.items():
            for seed in (0, 1):
                R = band_draws(model, held, block, vstd, args.draws, seed)
                p5, p50, p95 = np.percentile(R, [5, 50, 95], axis=0)
                for j, a in enumerate(AXES):
                    inside = bool(p5[j] <= flown[j] <= p95[j])
                    cover.setdefault((name, seed), []).append(inside)
                    rows.append((held.name, a, name, seed, p5[j], p50[j], p95[j], flown[j],
                                 "inside" if inside else ("below" if flown[j] < p5[j]
                                                          else "above"), p95[j] / p5[j]))
    print(f"# {args.draws} draws per flight, model, seed; {time.perf_counter() - tic:.0f} s")
    print("| held out | axis | disturbance | seed | p5 | p50 | p95 | flown | where | p95/p5 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join([*map(str, r[:4]), *(f"{v:.4f}" for v in r[4:8]), r[8],
                                 f"{r[9]:.2f}"]) + " |")
    print()
    for (name, seed), c in cover.items():
        print(f"coverage {name} seed {seed}: {sum(c)}/{len(c)} = {sum(c) / len(c):.0%}")
    for name in ("gauss_markov", "spectral"):
        sh = [r[9] for r in rows if r[2] == name]
        print(f"sharpness {name}: median p95/p5 {np.median(sh):.2f}, max {max(sh):.2f}")


if __name__ == "__main__":
    main()
