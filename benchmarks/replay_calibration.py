"""Calibration and discrimination of the M100 replay band (issue 18).

Runs ``recipes/m100_replay.yaml`` once (identify, synthesize, validate with ``--runs N``), then
validates variants of its scenario on the same controllers, each with the same draws:

- ``shipped``: the identified disturbance and sensing (as the recipe ships);
- ``no sensing`` / ``no disturbance`` / ``neither``: what each component contributes;
- ``delays 0`` / ``delays x2``: the plant's input delays zeroed or doubled (``mismatch.delay``);

and prints, per variant and controller (``flown``: the law recovered from the log; ``dyn``: the
paper's printed law), the band p5 / p50 / p95 of the steady-window RMSE of the logged pose on
x, y, z and psi, the flown value, where it falls and p95 / p5. A band that discriminates has the
flown value outside on at least one axis for every variant but ``shipped``.

    python benchmarks/replay_calibration.py [--runs 100] [--seed 0] [--work /tmp/qs-replay]
"""

from __future__ import annotations

import argparse
import copy
import json
import subprocess
import sys
import time
from pathlib import Path

import yaml

from quadsyn.evaluate.sweep_stats import calibration

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {
    "shipped": {},
    "no sensing": {"sensing": "none"},
    "no disturbance": {"disturbance": "none"},
    "neither": {"disturbance": "none", "sensing": "none"},
    "delays 0": {"mismatch": {"delay": 0.0}},
    "delays x2": {"mismatch": {"delay": 2.0}},
}


def absolute(recipe: dict, base: Path) -> dict:
    """The recipe with every log path made absolute (it is written elsewhere)."""
    r = copy.deepcopy(recipe)
    ident = r.get("identify", {})
    for k in ("logs", "validation_logs"):
        ident[k] = [str((base / p).resolve()) for p in ident.get(k, [])]
    for c in r["synthesize"]["controllers"]:
        if isinstance(c.get("log"), dict):
            c["log"]["path"] = str((base / c["log"]["path"]).resolve())
    for s in r["validate"]["scenarios"]:
        s["reference"]["path"] = str((base / s["reference"]["path"]).resolve())
    return r


def quadsyn(*args) -> None:
    subprocess.run([sys.executable, "-m", "quadsyn.cli", "--quiet", *args], check=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--work", default="/tmp/qs-replay")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    args = ap.parse_args()
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    src = ROOT / "recipes" / "m100_replay.yaml"
    base = absolute(yaml.safe_load(src.read_text()), src.parent)
    base["validate"]["sweep"] = {"runs": args.runs, "seed": args.seed}
    rows = []
    for i, name in enumerate(args.variants.split(",")):
        r = copy.deepcopy(base)
        for s in r["validate"]["scenarios"]:
            s["plant"].update(VARIANTS[name])
        path = work / f"variant{i}.yaml"
        path.write_text(yaml.safe_dump(r, sort_keys=False))
        out = work / f"run{i}"
        tic = time.perf_counter()
        if i == 0:
            quadsyn("run", str(path), "--out", str(out), "--force")
        else:
            quadsyn("validate", str(path), "--controllers", str(work / "run0" / "synthesize"),
                    "--out", str(out / "validate"))
        wall = time.perf_counter() - tic
        m = json.loads((out / "validate" / "metrics.json").read_text())
        for entry in m["scenarios"].values():
            for ctrl, cm in entry["controllers"].items():
                cal = calibration(entry["flown"], cm["sweep"])
                rows.append((name, ctrl, cal, wall))
    print(f"# {args.runs} draws, seed {args.seed}")
    print("| variant | controller | band of | " + " | ".join(
        f"{a}: p5 / p50 / p95 (flown, where, p95/p5)" for a in ("x", "y", "z", "psi"))
          + " | inside | wall s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, ctrl, cal, wall in rows:
        cells = []
        for a in ("x", "y", "z", "psi"):
            c = cal["axes"].get(a)
            cells.append("–" if c is None else
                         f"{c['p5']:.4f} / {c['p50']:.4f} / {c['p95']:.4f} ({c['flown']:.4f}, "
                         f"{c['where']}, {c['sharpness']:.2f})")
        print(f"| {name} | {ctrl} | {cal['metric']} | " + " | ".join(cells)
              + f" | {cal['inside']}/4 | {wall:.0f} |")


if __name__ == "__main__":
    main()
