"""Identification speed: one hour of 50 Hz synthetic flight, against the M100 flights' size.

    python benchmarks/bench_identify.py

Prints wall time of each identification step on 180 000 samples and, as the same-run baseline,
on one 60 s M100-sized log (1 800 samples); the ratio shows how the cost scales with log length.
"""

import time
import warnings

import numpy as np

from quadsyn.identify.fit import IdentifyOptions, identify
from quadsyn.logs.flightlog import DataWarning
from quadsyn.synthetic import TRUE_PARAMS, synthetic_log


def timed(fn, repeat=1):
    best = np.inf
    for _ in range(repeat):
        tic = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - tic)
    return best, out


def main():
    warnings.simplefilter("ignore", DataWarning)
    short = synthetic_log("60 s", duration_s=60, rate_hz=30, seed=1, jitter=0.1, noise=(0.02, 0.01))
    long = synthetic_log("1 h", duration_s=3600, rate_hz=50, seed=2, jitter=0.1, noise=(0.02, 0.01))
    print(f"{'case':<34}{'samples':>9}{'short [s]':>11}{'1 h [s]':>10}{'ratio':>8}")
    cases = (("least squares, delays known", IdentifyOptions(delay="none", refine="none")),
             ("+ delay search", IdentifyOptions(refine="none")),
             ("+ output error (default)", IdentifyOptions()))
    for label, opts in cases:
        ts, _ = timed(lambda opts=opts: identify([short], opts), repeat=3)
        tl, r = timed(lambda opts=opts: identify([long], opts))
        print(f"{label:<34}{long.n:>9}{ts:>11.3f}{tl:>10.2f}{tl / ts:>8.0f}")
    err = np.abs(r.model.params - TRUE_PARAMS)[TRUE_PARAMS != 0] / TRUE_PARAMS[TRUE_PARAMS != 0]
    print(f"1 h default fit: max relative parameter error {err.max():.2%}, "
          f"delays {np.round(r.model.delay_s, 3).tolist()}")


if __name__ == "__main__":
    main()
