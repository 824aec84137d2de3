"""Software in the loop: every exportable controller of a recipe flown in Python and as its
exported C step (``implementation: c``, :mod:`quadsyn.export.sil`) on the recipe's scenarios, in
full; prints the largest state and command difference per scenario x controller.

usage: python benchmarks/sil_agreement.py RECIPE SYNTHESIZE_FOLDER
(e.g. after ``quadsyn run recipes/paper_table2.yaml --out out``: ``... out/synthesize``).
"""

import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from quadsyn.export import exportable
from quadsyn.export.sil import c_library
from quadsyn.recipe import load_recipe
from quadsyn.stages.fly import flights, fly
from quadsyn.stages.validate import load_controllers


def main(recipe_path: str, synth: str) -> None:
    """Fly and compare every exportable controller of ``recipe_path`` (artifacts in ``synth``)."""
    recipe = load_recipe(Path(recipe_path))
    arts = load_controllers(recipe, Path(synth), None)
    libs = {}
    for scen, fl in flights(recipe, arts).items():
        for name in fl.scenario.controllers:
            kind = arts[name]["type"]
            if kind not in exportable():
                print(f"{scen} {name}: type {kind} has no C export")
                continue
            if name not in libs:
                tic = time.perf_counter()
                libs[name] = c_library(name, arts[name])
                print(f"  {name}: C library built in {time.perf_counter() - tic:.1f} s")
            c = replace(fl, scenario=fl.scenario.replace(implementation="c"),
                        c_libraries={name: libs[name]})
            rp, _, _ = fly(fl, name)
            rc, _, _ = fly(c, name)
            print(f"{scen} {name} ({kind}): {rp.X.shape[0]} samples, max |X_C - X_Python| "
                  f"{np.max(np.abs(rc.X - rp.X)):.3g}, max |u_C - u_Python| "
                  f"{np.max(np.abs(rc.control_u - rp.control_u)):.3g}", flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:3])
