"""Speed of the baseline controllers and of the closed-loop simulator.

    python benchmarks/bench_baseline.py

Times, in one run on the model of quadsyn.synthetic (M100-like, delays 0.09-0.22 s):
- the controller step of the kinematic and dynamic-compensation laws with delay prediction by
  the exact linear map, against the same laws with prediction by RK4 (the same-run baseline),
  and against the paper's reported 0.054 ms and 0.141 ms;
- a 30 s Table 2 scenario at dt = 0.01 s with the kinematic controller.
"""

import time

import numpy as np

from quadsyn.controllers.baseline import DynamicCompensationController, KinematicController
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import Lissajous
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

REF = Lissajous([3, 3, 1.5, 0], [0.4, 0.8, 0.2, 0], [3, 0, 8, 0])
X0 = np.array([0, 0, 1, 0, 0, 0, 0, 0.0])
K1, K2, K3, K4 = np.ones(4), np.array([2.0, 2, 2, 10]), np.ones(4), np.ones(4)
PAPER_MS = {"kinematic": 0.054, "dynamic": 0.141}


def step_ms(ctrl, n=3000):
    rng = np.random.default_rng(0)
    xs = X0 + rng.normal(0, 0.3, (n, 8))
    ctrl.reset()
    ts = []
    for k in range(n):
        tic = time.perf_counter()
        ctrl(0.03 * k, xs[k], REF)
        ts.append(time.perf_counter() - tic)
    return 1e3 * np.median(ts), 1e3 * np.percentile(ts, 95)


def main():
    model = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
    print(f"{'controller step':<44}{'median ms':>10}{'p95 ms':>9}{'vs RK4':>8}{'vs paper':>10}")
    for label, make in (("kinematic", lambda: KinematicController("k", model, K1, K2)),
                        ("dynamic", lambda: DynamicCompensationController("d", model, K1, K2,
                                                                          K3, K4))):
        fast = make()
        slow = make()
        slow.predictor.linear = False          # same predictions, integrated by RK4
        med, p95 = step_ms(fast)
        med_slow, _ = step_ms(slow, n=300)
        print(f"{label + ' + exact delay prediction':<44}{med:>10.4f}{p95:>9.4f}"
              f"{med / med_slow:>8.3f}{med / PAPER_MS[label]:>10.2f}")
        print(f"{label + ' + RK4 delay prediction (baseline)':<44}{med_slow:>10.4f}")
    kin = KinematicController("k", model, K1, K2)
    tic = time.perf_counter()
    simulate(model, kin, REF, X0, 30.0, 0.01)
    sim = time.perf_counter() - tic
    kin_nd = KinematicController("k", model, K1, K2, predict=False)
    tic = time.perf_counter()
    simulate(model, kin_nd, REF, X0, 30.0, 0.01)
    sim_nd = time.perf_counter() - tic
    print(f"30 s Table 2 at dt = 0.01 s, kinematic with prediction: {sim:.3f} s "
          f"({sim / sim_nd:.2f} x the run without prediction, {sim_nd:.3f} s)")


if __name__ == "__main__":
    main()
