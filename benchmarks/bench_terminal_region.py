"""Per-step solve times of the terminal-region NMPC against the quasi-infinite-horizon NMPC.

Runs every scenario of ``recipes/terminal_region.yaml`` with both controllers and each solver
(sqp = CasADi sqpmethod + qrqp, rti = one SQP iteration, ipopt warm-started) and prints the median,
p95 and max solve time per control step, the fallbacks, whether the terminal constraint held at every
solve, and every time as a ratio against ``terminal_region_nmpc`` with ``sqp`` in the same run.

    python benchmarks/bench_terminal_region.py [--solvers sqp rti ipopt] [--duration 5]
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np
import yaml

from quadsyn.controllers import terminal_region_nmpc as m
from quadsyn.controllers.base import SynthesisContext
from quadsyn.models.translational import TranslationalPlant
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import make_reference

RECIPE = Path(__file__).parents[1] / "recipes" / "terminal_region.yaml"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", nargs="+", default=list(m.SOLVERS))
    ap.add_argument("--duration", type=float, default=5.0)
    args = ap.parse_args(argv)
    recipe = yaml.safe_load(RECIPE.read_text())
    arts = {}
    for i, spec in enumerate(recipe["synthesize"]["controllers"]):
        ctype = m.TERMINAL_REGION if spec["type"] == "terminal_region_nmpc" else m.QUASI_INFINITE
        arts[spec["name"]] = ctype.synthesize(copy.deepcopy(spec), f"synthesize.controllers[{i}]",
                                              SynthesisContext(artifacts=dict(arts)))
    plant = TranslationalPlant()
    rows = []
    for solver in args.solvers:
        for name, art in arts.items():
            ctrl = m.TerminalSetNMPC(art, solver=solver)
            times, fallbacks, term_ok, final = [], 0, True, []
            for sc in recipe["validate"]["scenarios"]:
                x0 = plant.initial_state(sc["initial"], "initial")
                ref = make_reference(sc["reference"], "reference")
                res = simulate(plant, ctrl, ref, x0, args.duration, recipe["validate"]["dt"])
                times += [d["solve_time_s"] for d in res.diagnostics]
                fallbacks += sum(d["fallback"] != "none" for d in res.diagnostics)
                term_ok &= all(d["terminal_constraint_ok"] for d in res.diagnostics)
                final.append(float(np.abs(res.X[-1]).max() / np.abs(x0).max()))
            t = np.array(times) * 1e3
            rows.append((solver, name, np.median(t), np.percentile(t, 95), t.max(), len(t), fallbacks,
                         term_ok, max(final)))
    base = next((r for r in rows if r[0] == "sqp" and arts[r[1]]["type"] == "terminal_region_nmpc"), rows[0])
    print(f"{'solver':7s} {'controller':5s} {'median ms':>9s} {'p95 ms':>7s} {'max ms':>7s} "
          f"{'ratio med':>9s} {'ratio p95':>9s} {'steps':>5s} {'fallb':>5s} {'term ok':>7s} {'|x_end|/|x0|':>12s}")
    for r in rows:
        print(f"{r[0]:7s} {r[1]:5s} {r[2]:9.3f} {r[3]:7.3f} {r[4]:7.2f} {r[2] / base[2]:9.2f} "
              f"{r[3] / base[3]:9.2f} {r[5]:5d} {r[6]:5d} {str(r[7]):>7s} {r[8]:12.4f}")
    print(f"ratios are against {base[0]} {base[1]} in this run")


if __name__ == "__main__":
    main()
