"""Speed of the baseline controllers and of the closed-loop simulator.

    python benchmarks/bench_baseline.py

Times, in one run on the model of quadsyn.synthetic (M100-like, delays 0.09-0.22 s):
- the controller step of the kinematic and dynamic-compensation laws with delay prediction:
  quadsyn's step function (prediction by the exact linear map and the law in one CasADi call),
  against the same-run baselines of the numpy laws with the same linear-map prediction and with
  prediction by RK4, and against the paper's reported 0.054 ms and 0.141 ms. "back to back" is
  a tight loop of calls; "closed loop" is the median the validation report shows (calls
  interleaved with the plant's integration, so colder caches);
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


def variants(make):
    """The step function (default), the numpy laws, the numpy laws with RK4 prediction."""
    fast, numpy_laws, rk4 = make(), make(), make()
    numpy_laws._step = rk4._step = None
    rk4.predictor.linear = False               # same predictions, integrated by RK4
    return {"step function": fast, "numpy laws": numpy_laws, "numpy laws + RK4": rk4}


def closed_loop_ms(ctrl, model):
    r = simulate(model, ctrl, REF, X0, 30.0, 0.01)
    return 1e3 * np.median(r.step_time_s)


def main():
    model = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
    print(f"{'controller step (ms)':<36}{'back to back':>13}{'p95':>8}{'closed loop':>12}"
          f"{'vs numpy':>9}{'vs paper':>9}")
    for label, make in (("kinematic", lambda: KinematicController("k", model, K1, K2)),
                        ("dynamic", lambda: DynamicCompensationController("d", model, K1, K2,
                                                                          K3, K4))):
        rows = {}
        for name, ctrl in variants(make).items():
            n = 3000 if name != "numpy laws + RK4" else 300
            med, p95 = step_ms(ctrl, n)
            rows[name] = (med, p95, closed_loop_ms(ctrl, model))
        base = rows["numpy laws"][2]
        for name, (med, p95, cl) in rows.items():
            print(f"{label + ', ' + name:<36}{med:>13.4f}{p95:>8.4f}{cl:>12.4f}"
                  f"{cl / base:>9.2f}{cl / PAPER_MS[label]:>9.2f}")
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
