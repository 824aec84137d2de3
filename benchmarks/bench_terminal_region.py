"""Terminal-region NMPC vs the quasi-infinite-horizon NMPC: synthesis figures, closed loops, speed.

Synthesizes both controllers of ``recipes/terminal_region.yaml`` and prints

1. the synthesized quantities against the slides (U, X~, V~, Q*, P, P for
   Q = diag(10,10,10,1,1,1), P_qM, alpha by each condition, set volumes and their ratios, also at
   the slides' alpha = 0.0035);
2. per start (every scenario of the recipe, its own duration, solver ``sqp``): the settling time of
   ``validate/metrics.json`` (position error below 5 % of its initial value for good), the time
   after which the full state error stays below 5 % of its initial norm, the time after which the
   state stays in the controller's terminal set, whether every solve met the terminal constraint,
   fallbacks, solves that stopped at max_iter, input-bound violations;
3. per solver (sqp = CasADi sqpmethod + qrqp, rti = one SQP iteration, ipopt warm-started), the
   median, p95 and max solve time per control step over all scenarios, as ratios against
   ``terminal_region_nmpc`` with ``sqp`` in the same run.

    python benchmarks/bench_terminal_region.py [--solvers sqp rti ipopt] [--duration S]
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np
import yaml

from quadsyn.controllers import terminal_region_nmpc as m
from quadsyn.controllers.base import synthesize_entry
from quadsyn.evaluate.metrics import settling_time
from quadsyn.models.translational import TranslationalPlant
from quadsyn.sets import terminal_region as tr
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.plants import initial_state
from quadsyn.sim.references import make_reference

RECIPE = Path(__file__).parents[1] / "recipes" / "terminal_region.yaml"
SLIDES_ALPHA = 0.0035


def _block(M, k):
    M = np.asarray(M)
    return M[np.ix_([k, k + 3], [k, k + 3])].round(2).tolist()


def synthesis_table(arts: dict) -> None:
    trn = next(a for a in arts.values() if a["type"] == "terminal_region_nmpc")
    qih = next(a for a in arts.values() if a["type"] == "quasi_infinite_nmpc")
    print("== synthesis")
    print(f"U = {np.round(trn['U'], 4).tolist()}   X = {trn['X']}   V = {trn['V']}")
    print(f"X_tilde = {np.round(trn['X_tilde'], 4).tolist()}   "
          f"V_tilde = {np.round(trn['V_tilde'], 4).tolist()}   "
          f"ratio interval X/V in {np.round(trn['ratio_interval'][0], 4).tolist()}")
    print(f"Q* (Q = 10 I) x/y block {_block(trn['Q_star'], 0)}, z block {_block(trn['Q_star'], 2)}")
    print(f"P  (Q = 10 I) x/y block {_block(trn['P'], 0)}, z block {_block(trn['P'], 2)}")
    _, _, P1 = tr.lemma3(trn["K"], np.diag([10, 10, 10, 1, 1, 1.0]), trn["r"], trn["U"][2],
                         trn["g"])
    print(f"P  (Q = diag(10,10,10,1,1,1)) x/y block {_block(P1, 0)}, z block {_block(P1, 2)}")
    gating = [k for k, c in trn["certificate"]["checks"].items() if c.get("gating", True)]
    print("terminal-region certificate: " + ", ".join(
        f"{k} {'ok' if c['passed'] else 'FAIL'} ({c['margin']:.3g})"
        for k, c in trn["certificate"]["checks"].items()) + f"; gating: {', '.join(gating)}")
    print(f"P_qM x/y block {_block(qih['P'], 0)}, z block {_block(qih['P'], 2)}")
    print(f"alpha certified = {qih['alpha']:.4g} (input bounds {qih['alpha_input']:.4g}, "
          f"exact remainder condition {'>= ' if qih['alpha_remainder_capped'] else ''}"
          f"{qih['alpha_remainder']:.4g}, "
          f"Lipschitz condition {qih['alpha_lipschitz']:.4g}; slides {SLIDES_ALPHA})")
    print("quasi-infinite certificate: " + ", ".join(
        f"{k} {'ok' if c['passed'] else 'FAIL'} ({c['margin']:.3g})"
        for k, c in qih["certificate"]["checks"].items()))
    vol_s = tr.ellipsoid_volume(qih["P"], SLIDES_ALPHA)
    vR, vB = trn["terminal_set_volume"], trn["bounding_set_volume"]
    vO, vO_lip = qih["terminal_set_volume"], qih["terminal_set_volume_lipschitz"]
    print(f"volumes: R_delta {vR:.4g}, B {vB:.4g}, Omega_alpha {vO:.4g} "
          f"(alpha {qih['alpha']:.4g}), {vO_lip:.4g} (Lipschitz alpha), "
          f"{vol_s:.4g} (slides' alpha)")
    print(f"ratios R_delta/Omega: {vR / vO:.4g} (certified alpha), "
          f"{vR / vO_lip:.4g} (Lipschitz), {vR / vol_s:.4g} (slides' alpha); "
          f"B/Omega: {vB / vO:.4g}, {vB / vO_lip:.4g}, "
          f"{vB / vol_s:.4g}")


def _stays_after(t, ok):
    """First time after which ``ok`` holds to the end; None if it does not hold at the end."""
    ok = np.asarray(ok, bool)
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float(t[0] if bad.size == 0 else t[bad[-1] + 1])


def _fmt(v):
    if isinstance(v, str):
        return f"{v:>7s}"
    return "  never" if v is None else f"{v:7.2f}"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", nargs="+", default=list(m.SOLVERS))
    ap.add_argument("--duration", type=float, default=None,
                    help="override every scenario's duration [s] (default: the recipe's)")
    args = ap.parse_args(argv)
    recipe = yaml.safe_load(RECIPE.read_text())
    arts = {}
    for i, spec in enumerate(recipe["synthesize"]["controllers"]):
        arts[spec["name"]] = synthesize_entry(copy.deepcopy(spec), f"synthesize.controllers[{i}]",
                                              artifacts=arts)
    synthesis_table(arts)
    plant = TranslationalPlant()
    dt = recipe["validate"]["dt"]
    rows, starts = [], []
    for solver in args.solvers:
        for name, art in arts.items():
            ctrl = m.TerminalSetNMPC(art, solver=solver)
            times, fallbacks, term_ok, final = [], 0, True, []
            for sc in recipe["validate"]["scenarios"]:
                x0 = initial_state("translational", sc["initial"], "initial")
                ref = make_reference(sc["reference"], "reference")
                res = simulate(plant, ctrl, ref, x0, args.duration or sc["duration_s"], dt)
                d = res.diagnostics
                times += [x["solve_time_s"] for x in d if x["status"] != "local"]
                fallbacks += sum(x["fallback"] for x in d)
                term_ok &= all(x["terminal_constraint_ok"] for x in d)
                final.append(float(np.abs(res.X[-1]).max() / np.abs(x0).max()))
                if solver == args.solvers[0]:
                    e = res.X - np.hstack([res.ref[:, :3], res.ref_rate[:, :3]])
                    en = np.linalg.norm(e, axis=1)
                    pos = np.linalg.norm(res.error[:, :3], axis=1)
                    lo, hi = np.array(art["u_min"]), np.array(art["u_max"])
                    outside = (res.control_u < lo - 1e-6) | (res.control_u > hi + 1e-6)
                    viol = int(np.sum(np.any(outside, axis=1)))
                    settle = settling_time(res.t, pos) if pos[0] > 1e-9 else "n/a"
                    starts.append((sc["name"], name, settle,
                                   _stays_after(res.t, en < 0.05 * en[0]),
                                   _stays_after(res.control_t, [x["in_terminal_set"] for x in d]),
                                   sum(x["terminal_constraint_ok"] for x in d), len(d),
                                   sum(x["fallback"] for x in d),
                                   sum(x["status"] == "feasible" for x in d), viol,
                                   max(x.get("terminal_use", 0.0) for x in d)))
            t = np.array(times) * 1e3
            rows.append((solver, name, np.median(t), np.percentile(t, 95), t.max(), len(t),
                         fallbacks, term_ok, max(final)))
    print(f"\n== closed loop per start (solver {args.solvers[0]}; times in s; settle is "
          "metrics.json's settling_time_s, n/a for a start at zero position error)")
    print(f"{'scenario':13s} {'ctrl':5s} {'settle':>7s} {'state5%':>7s} {'in set':>7s} "
          f"{'term ok':>9s} {'fallb':>5s} {'maxit':>5s} {'u viol':>6s} {'max use':>7s}")
    for s in starts:
        print(f"{s[0]:13s} {s[1]:5s} {_fmt(s[2])} {_fmt(s[3])} {_fmt(s[4])} {s[5]:4d}/{s[6]:<4d} "
              f"{s[7]:5d} {s[8]:5d} {s[9]:6d} {s[10]:7.4f}")
    base = next((r for r in rows
                 if r[0] == "sqp" and arts[r[1]]["type"] == "terminal_region_nmpc"), rows[0])
    print("\n== solve time per control step [ms]")
    print(f"{'solver':7s} {'controller':5s} {'median ms':>9s} {'p95 ms':>7s} {'max ms':>7s} "
          f"{'ratio med':>9s} {'ratio p95':>9s} {'steps':>5s} {'fallb':>5s} {'term ok':>7s} "
          f"{'|x_end|/|x0|':>12s}")
    for r in rows:
        print(f"{r[0]:7s} {r[1]:5s} {r[2]:9.3f} {r[3]:7.3f} {r[4]:7.2f} {r[2] / base[2]:9.2f} "
              f"{r[3] / base[3]:9.2f} {r[5]:5d} {r[6]:5d} {str(r[7]):>7s} {r[8]:12.4f}")
    print(f"ratios are against {base[0]} {base[1]} in this run")


if __name__ == "__main__":
    main()
