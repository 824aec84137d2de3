"""Speed of the motor-level controllers, as ratios against baselines measured in the same run.

Prints, on the ME-425 airframe and the regulation scenario (2 m in x, y, z and 45 deg yaw):
the QP time per subsystem for the warm-started DAQP solver (baseline) against cold starts and
other QP solvers, the full-state NMPC step against the four linear QPs, and the terminal-set
computation per subsystem against the LQR design (discretization + Riccati) it starts from.

Run: python benchmarks/bench_linear_mpc.py
"""

from __future__ import annotations

import time

import numpy as np

from quadsyn.controllers import full_state_nmpc as fn
from quadsyn.controllers import linear_mpc as lm
from quadsyn.controllers import synthesize_entry
from quadsyn.controllers.motor_design import SUBS, constraint_polytope, dlqr
from quadsyn.models import rigid_body as rb
from quadsyn.sets.invariant import max_invariant_set
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.plants import initial_state
from quadsyn.sim.references import Steps

REF = Steps([0.0], [[0.0, 0.0, 0.0, 0.0]])


def qp_times(art, cold=False, duration=10.0, via_casadi=False):
    ctrl = lm.build(art)
    if via_casadi:                                # DAQP through CasADi's conic interface
        ctrl.mpcs = {s: lm.SubsystemMPC(art["subsystems"][s], int(art["N"]), art["solver"],
                                        via_casadi=True) for s in SUBS}
    plant = rb.RigidBodyPlant(rb.ME425)
    x0 = initial_state("rigid_body", {"position": [2, 2, 2], "yaw_deg": 45}, "initial")
    if cold:                                      # forget the previous plan before each step
        inner = ctrl._compute

        def compute(*a, **k):
            for m in ctrl.mpcs.values():
                m.reset()
            return inner(*a, **k)
        ctrl._compute = compute
    res = simulate(plant, ctrl, REF, x0, duration, 0.01)
    df = res.diagnostics_frame()
    return {s: df[f"{s}_solve_time_s"].to_numpy() for s in SUBS}, res.step_time_s


def own_api_against_conic(art, rounds=3):
    """DAQP's own API against DAQP through CasADi conic: runs interleaved, medians pooled."""
    qp = {False: {s: [] for s in SUBS}, True: {s: [] for s in SUBS}}
    step = {False: [], True: []}
    for _ in range(rounds):
        for via in (True, False):
            t, st = qp_times(art, via_casadi=via)
            for s in SUBS:
                qp[via][s].append(t[s])
            step[via].append(st)
    print("linear MPC, DAQP's own Python API (after) against DAQP through CasADi conic (before),"
          f" {rounds} interleaved runs each; median per QP (ms)")
    for s in SUBS:
        before, after = (np.median(np.concatenate(qp[v][s])) * 1e3 for v in (True, False))
        print(f"  {s:4s} before {before:7.4f}  after {after:7.4f}  "
              f"after/before {after / before:.3f}")
    before, after = (np.concatenate(step[v]) * 1e3 for v in (True, False))
    print(f"  controller step (4 QPs + targets), median ms: before {np.median(before):.4f} "
          f"(p95 {np.percentile(before, 95):.4f}), after {np.median(after):.4f} "
          f"(p95 {np.percentile(after, 95):.4f}); after/before "
          f"{np.median(after) / np.median(before):.3f}")


def main():
    spec = {"name": "lmpc", "type": "linear_mpc"}
    base_art = synthesize_entry(spec, "bench")
    own_api_against_conic(base_art)
    warm, warm_step = qp_times(base_art)
    print("linear MPC, QP per subsystem (median / p95 / max, ms), warm-started daqp = baseline")
    for s in SUBS:
        t = warm[s] * 1e3
        print(f"  {s:4s} {np.median(t):7.3f} {np.percentile(t, 95):7.3f} {t.max():7.3f}")
    base = {s: np.median(warm[s]) for s in SUBS}
    cold, _ = qp_times(base_art, cold=True)
    print("  cold-started daqp / warm daqp (median):",
          ", ".join(f"{s} {np.median(cold[s]) / base[s]:.2f}" for s in SUBS))
    for solver in ("osqp",):           # qpoases measured at 1.1-1.2x (and prints a banner)
        art = dict(base_art, solver=solver)
        t, _ = qp_times(art)
        print(f"  {solver} / daqp (median):",
              ", ".join(f"{s} {np.median(t[s]) / base[s]:.2f}" for s in SUBS))
    lin_step = np.median(warm_step)
    nm = fn.build(synthesize_entry({"name": "nmpc", "type": "full_state_nmpc"}, "bench"))
    plant = rb.RigidBodyPlant(rb.ME425)
    x0 = initial_state("rigid_body", {"position": [2, 2, 2], "yaw_deg": 45}, "initial")
    res = simulate(plant, nm, REF, x0, 10.0, 0.01)
    nm_step = res.step_time_s
    print(f"controller step (median ms): linear MPC (4 QPs) {lin_step * 1e3:.3f}, full-state NMPC "
          f"{np.median(nm_step) * 1e3:.2f} (p95 {np.percentile(nm_step, 95) * 1e3:.2f}); "
          f"NMPC / linear = {np.median(nm_step) / lin_step:.1f}")
    af = rb.ME425
    xs, us = rb.trim(af)
    A, B = rb.linearize(af, xs, us)
    print("terminal sets (s) against the LQR design they start from (ratio):")
    for s, (Ac, Bc, Cc) in rb.decompose(A, B, rb.input_matrix(af)).items():
        sub = base_art["subsystems"][s]
        tic = time.perf_counter()
        Ad, Bd, _ = rb.discretize(Ac, Bc, Cc, base_art["Ts"])
        K, _ = dlqr(Ad, Bd, np.asarray(sub["Q"]), np.asarray(sub["R"]))
        t_lqr = time.perf_counter() - tic
        lo, hi = sub["input_bounds"]
        ang = np.deg2rad(base_art["angle_limit_deg"] - base_art["angle_tightening_deg"])
        _, XU = constraint_polytope(s, K, lo, hi, ang, None)
        tic = time.perf_counter()
        omega, iters = max_invariant_set(Ad + Bd @ K, XU)
        t_set = time.perf_counter() - tic
        print(f"  {s:4s} {t_set:6.3f} s  ({iters} iterations, {omega.n_rows} rows)  "
              f"x{t_set / t_lqr:,.0f} the LQR design ({t_lqr * 1e3:.2f} ms)")


if __name__ == "__main__":
    main()
