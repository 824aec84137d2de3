"""Chattering of the terminal-region NMPC: the slides' thrust cost ``r_T (T - g)^2`` (before)
against the vertical-thrust cost ``r_T (T cos(phi) cos(theta) - g)^2`` (after), on every scenario
of ``recipes/terminal_region.yaml``.

Prints

1. the diagnosis: in thrust-vector coordinates ``w = R(u) T e3`` (in which the model is linear,
   ``xi_ddot = w - g e3``) the slides' stage cost has the curvature
   ``d2l/dw_x^2 = 2 r_T (1 - g/T) + 2 r_theta / T^2`` at ``w = (0, 0, T)`` (eq. D1), negative for
   ``T < T* = (g + sqrt(g^2 - 4 r_theta/r_T)) / 2``: below T* tilting the thrust away from the
   vertical sheds vertical acceleration more cheaply than lowering T, and an alternating tilt
   sheds it without a net lateral push. The vertical-thrust cost has ``2 r_theta / T^2 > 0``.
   Both are checked against central differences of the controller's own stage cost;
2. along the far-moving closed loop with the slides' cost: per control step T, phi, theta, which
   terminal-box rows are active (multiplier > 1e-6) and whether T < T*;
3. along the after-controller's (smooth) closed loop, the smallest eigenvalue of each OCP
   cost's Hessian (single shooting, central differences) in the 2N roll/pitch values of the
   after-plan, with the vertical thrust of every step and the terminal x, y, vx, vy held
   (the directions the terminal box leaves free): negative means the smooth plan is a saddle
   of that cost, and the optimum moves along an alternating tilt to the tilt bound;
4. per scenario, cost and solver: RMSE (x, y, z), the chattering metric of metrics.json
   (sign changes of du per second, total variation per second, per input), the reversals in
   0.6-1.1 s, fallbacks, solves stopped at max_iter, SQP iterations (median / max), and the same
   metric for the local law u_b(a_ref + K e) flown alone (saturated), the unforced reference.

    python benchmarks/terminal_region_chattering.py [--solvers sqp ipopt]
"""

from __future__ import annotations

import argparse
import copy
import math
from pathlib import Path

import numpy as np
import scipy.linalg as sl
import yaml

from quadsyn.controllers import terminal_region_nmpc as m
from quadsyn.controllers.base import synthesize_entry
from quadsyn.evaluate.metrics import chattering
from quadsyn.models.translational import TranslationalPlant
from quadsyn.sets import terminal_region as tr
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.plants import initial_state
from quadsyn.sim.references import make_reference

RECIPE = Path(__file__).parents[1] / "recipes" / "terminal_region.yaml"
WINDOW = (0.6, 1.1)


class LocalLaw:
    """The saturated local controller of a TerminalSetNMPC flown alone (no optimisation)."""

    def __init__(self, ctrl):
        self.ctrl, self.period, self.name = ctrl, ctrl.period, "local"
        self.level, self.diagnostics = ctrl.level, {}

    def reset(self):
        pass

    def __call__(self, t, x, ref):
        Xr, _, ddp = self.ctrl._refs(t, ref)
        return self.ctrl._local_sat(np.asarray(x) - Xr[:, 0], ddp[0])


def window_reversals(res, window=WINDOW) -> dict:
    """Sign changes of du per second over the control steps inside ``window``."""
    t = res.control_t
    k = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    return chattering(t[k], res.control_u[k], res.input_names)["sign_changes_per_s"]


def curvature_table(art) -> None:
    g, r = art["g"], np.asarray(art["r"], float)
    T_star = (g + math.sqrt(g ** 2 - 4 * r[2] / r[0])) / 2
    print(f"== 1. curvature along w_x at w = (0, 0, T) (eq. D1); T* = {T_star:.4f} m/s^2 "
          f"(r = {r.tolist()})")
    h = 1e-4
    for T in (9.5, 9.6, T_star, 9.8, 10.0):
        row = []
        for cost in ("magnitude", "vertical"):
            ws = np.array([[-h, 0, T], [0, 0, T], [h, 0, T]])         # thrust vectors
            u = np.column_stack([np.linalg.norm(ws, axis=1), np.arcsin(-ws[:, 1] / np.linalg.norm(
                ws, axis=1)), np.arctan2(ws[:, 0], ws[:, 2])])
            lv = tr.stage_cost(np.zeros((3, 6)), u, np.eye(6), r, g, cost)
            fd = (lv[0] - 2 * lv[1] + lv[2]) / h ** 2
            closed = (2 * r[0] * (1 - g / T) if cost == "magnitude" else 0.0) + 2 * r[2] / T ** 2
            row.append(f"{cost}: {fd:+.5f} (closed form {closed:+.5f})")
        print(f"T = {T:.4f}: " + "   ".join(row))
    return T_star


def trace_table(arts, recipe, T_star) -> None:
    sc = next(s for s in recipe["validate"]["scenarios"] if s["name"] == "far-moving")
    ctrl = m.TerminalSetNMPC(arts["magnitude"], solver="sqp")
    rows = []

    class Recorder:
        period, name, level = ctrl.period, ctrl.name, ctrl.level

        def reset(self):
            ctrl.reset()

        @property
        def diagnostics(self):
            return ctrl.diagnostics

        def __call__(self, t, x, ref):
            u = ctrl(t, x, ref)
            lam = ctrl._lam_g[ctrl.n_x:] if ctrl._lam_g is not None else np.zeros(6)
            rows.append((t, u, [n for n, v in zip(("x", "y", "z", "vx", "vy", "vz"), lam)
                                if abs(v) > 1e-6]))
            return u

    x0 = initial_state("translational", sc["initial"], "initial")
    simulate(TranslationalPlant(), Recorder(), make_reference(sc["reference"], "reference"), x0,
             1.5, recipe["validate"]["dt"])
    print("\n== 2. far-moving, slides' cost, sqp: t, T, phi, theta, active terminal rows, T < T*")
    for t, u, act in rows:
        print(f"{t:4.1f}  T {u[0]:7.4f}  phi {u[1]:+.4f}  theta {u[2]:+.4f}  "
              f"active {','.join(act) or '-':14s} {'T < T*' if u[0] < T_star else ''}")


def tilt_hessian(arts, recipe, times=(0.4, 0.6, 0.8, 1.0)) -> None:
    """Smallest eigenvalue of each cost's Hessian in the 2N tilt directions at the after-plan."""
    sc = next(s for s in recipe["validate"]["scenarios"] if s["name"] == "far-moving")
    ref = make_reference(sc["reference"], "reference")
    x0 = initial_state("translational", sc["initial"], "initial")
    print("\n== 3. far-moving, along the after-controller's closed loop: smallest eigenvalue of "
          "the OCP cost's Hessian in the roll/pitch of the after-plan (vertical thrust and "
          "terminal x, y, vx, vy held; < 0: the smooth plan is a saddle of that cost)")
    for tw in times:
        after = m.TerminalSetNMPC(arts["vertical"], solver="sqp")
        x = simulate(TranslationalPlant(), after, ref, x0, tw, recipe["validate"]["dt"]).X[-1]
        after.reset()
        U = np.column_stack([after(tw, x, ref), after._plan])          # the whole plan (3, N)
        Xr, _, ddp = after._refs(tw, ref)
        n, h = 2 * U.shape[1], 1e-3

        def plan(dv, U=U):
            dU = np.zeros_like(U)
            dU[1:] = dv.reshape(2, -1)
            return keep_vertical(U, dU)

        def end(dv, c=after, x=x, Xr=Xr, ddp=ddp):
            return c._rollout(x, plan(dv), Xr, ddp)[0][[0, 1, 3, 4], -1]

        E = np.eye(n)
        grad = np.array([(end(h * e) - end(-h * e)) / (2 * h) for e in E])      # (n, 4)
        Z = sl.null_space(grad.T)
        row = [f"t = {tw:.1f} s, T over the plan {U[0].min():.3f}-{U[0].max():.3f}"]
        for cost, art in arts.items():
            J = [[shooting_cost(after, art, cost, x, plan(h * (si * E[i] + sj * E[j])), ref, tw)
                  for si, sj in ((1, 1), (1, -1), (-1, 1), (-1, -1))] for i in range(n)
                 for j in range(n)]
            H = np.array([(j[0] - j[1] - j[2] + j[3]) / (4 * h * h) for j in J]).reshape(n, n)
            row.append(f"{cost} {np.linalg.eigvalsh(Z.T @ (H + H.T) / 2 @ Z).min():+.4f}")
        print(";  ".join(row))


def keep_vertical(U, dU):
    """``U + dU`` with T rescaled so that every step keeps its vertical thrust T c_phi c_theta."""
    V = U + dU
    V[0] = U[0] * np.cos(U[1]) * np.cos(U[2]) / (np.cos(V[1]) * np.cos(V[2]))
    return V


def shooting_cost(c, art, cost, x, U, ref, t) -> float:
    """The OCP's cost (Simpson stage cost + terminal cost) of the plan ``U`` from ``x``."""
    r, Q, P = (np.asarray(art[k], float) for k in ("r", "Q", "P"))
    d, g = c.delta, c.g
    Xr, _, ddp = c._refs(t, ref)
    X = np.column_stack([x, c._rollout(x, U, Xr, ddp)[0]])
    tot = 0.0
    for k in range(U.shape[1]):
        xk, uk = X[:, k], U[:, k]
        a = np.asarray(m.tm.f(xk, uk, c.psi, g))[3:]
        xm = np.concatenate([xk[:3] + d / 2 * xk[3:] + d ** 2 / 8 * a, xk[3:] + d / 2 * a])
        ls = tr.stage_cost(np.vstack([xk, xm, X[:, k + 1]]) - Xr[:, 2 * k:2 * k + 3].T,
                           np.tile(uk, (3, 1)), Q, r, g, cost)
        tot += d / 6 * (ls[0] + 4 * ls[1] + ls[2])                # Simpson
    eN = X[:, -1] - Xr[:, -1]
    return float(tot + eN @ P @ eN)


def closed_loops(arts, recipe, solvers) -> None:
    plant = TranslationalPlant()
    dt = recipe["validate"]["dt"]
    print("\n== 4. closed loops: RMSE x y z [m]; sign changes of du /s and TV /s per input "
          f"(T, phi, theta); reversals /s in {WINDOW[0]}-{WINDOW[1]} s; fallbacks; max_iter stops; "
          "iterations median/max; solve time median/p95 [ms] (ratio of medians against the slides' "
          "cost with sqp, same run)")
    for sc in recipe["validate"]["scenarios"]:
        x0 = initial_state("translational", sc["initial"], "initial")
        ref = make_reference(sc["reference"], "reference")
        runs = [("local law", LocalLaw(m.TerminalSetNMPC(arts["vertical"], solver="sqp")))]
        runs += [(f"{cost} {s}", m.TerminalSetNMPC(arts[cost], solver=s))
                 for s in solvers for cost in ("magnitude", "vertical")]
        base = None
        for label, ctrl in runs:
            res = simulate(plant, ctrl, ref, x0, sc["duration_s"], dt)
            rmse = np.sqrt(np.mean(res.error[:, :3] ** 2, axis=0))
            ch = chattering(res.control_t, res.control_u, res.input_names)
            win = window_reversals(res)
            d = res.diagnostics
            it = [x.get("iterations", 0) for x in d] or [0]
            ms = 1e3 * np.array([x.get("solve_time_s", 0.0) for x in d])
            base = base if label != "magnitude sqp" else np.median(ms)
            print(f"{sc['name']:13s} {label:15s} rmse {np.round(rmse, 4).tolist()}  "
                  f"sc/s {[round(v, 2) for v in ch['sign_changes_per_s'].values()]}  "
                  f"tv/s {[round(v, 3) for v in ch['total_variation_per_s'].values()]}  "
                  f"win {[round(v, 1) for v in win.values()]}  "
                  f"fb {sum(bool(x.get('fallback')) for x in d)}  "
                  f"maxit {sum(x.get('status') == 'feasible' for x in d)}  "
                  f"it {np.median(it):.0f}/{max(it)}  solve ms {np.median(ms):.2f}/"
                  f"{np.percentile(ms, 95):.2f}"
                  + (f" ({np.median(ms) / base:.2f})" if base else ""))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", nargs="+", default=["sqp", "ipopt"])
    args = ap.parse_args(argv)
    recipe = yaml.safe_load(RECIPE.read_text())
    spec = next(s for s in recipe["synthesize"]["controllers"]
                if s["type"] == "terminal_region_nmpc")
    arts = {cost: synthesize_entry(dict(copy.deepcopy(spec), thrust_cost=cost),
                                   "synthesize.controllers[0]") for cost in m.THRUST_COSTS[::-1]}
    for cost, a in arts.items():
        c3 = a["certificate"]["checks"]
        print(f"certificate ({cost}): passed {a['certificate']['passed']}, C3_decrease margin "
              f"{c3['C3_decrease']['margin']:.5f}, C3_on_B {c3['C3_on_B']['margin']:.5f}")
    T_star = curvature_table(arts["magnitude"])
    trace_table(arts, recipe, T_star)
    tilt_hessian(arts, recipe)
    closed_loops(arts, recipe, args.solvers)


if __name__ == "__main__":
    main()
