"""The table of hostile inputs tried through the command line (issue 14), by family and class.

Runs every case of the committed corpus (tests/hostile/corpus/cases.yaml) and the generated
classes of tests/hostile/generators.py (random corruptions of the shipped recipes, of a model and
a controller YAML, of CSV logs, MATLAB encodings and bytes, ULog bytes) through the CLI's Typer
app in-process (no subprocess), each in a scratch folder with a 120 s alarm, and prints

    family | class | cases | exit 0 | exit 2 | exit 1 | hang | silent acceptance | files lost
    | other

where "files lost" counts cases in which a user's file (the corpus's ``setup`` user files: a
notes file in --out, a manifest.json, a page given as report's --out, a folder named like
quadsyn's backup) was replaced or deleted, "silent acceptance" is exit 0 where the input must
be refused (corpus cases listed with
exit 2; generated inputs whose damage cannot be repaired: time not in seconds or going back, a
PX4 log without setpoints, MATLAB variables holding text/cells/structs/sparse/complex/nothing),
and "other" counts refusals whose stderr was not one line matching the manifest, or that wrote
something. Generated inputs that may legitimately be accepted (a corruption inside a comment)
count as exit 0 without blame. The identify report (matplotlib figures, seconds per accepted
log) is replaced by an empty page for the generated CSV/MATLAB/ULog inputs only: the reader and
the whole fit still run. Finally the hypothesis examples per test of tests/hostile/ are counted
from their @settings.

Usage: python benchmarks/hostile_table.py [--per-class N] [--corpus-only]
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import importlib
import random
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests"), str(ROOT / "tests" / "hostile")]

import numpy as np  # noqa: E402
import scipy.io as sio  # noqa: E402
from generators import (  # noqa: E402
    ENCODINGS,
    MAT_VARIABLES,
    REFUSED_ENCODINGS,
    TEXTS,
    corrupt_recipe,
    corrupted_csv,
    damaged,
    m100_mat,
)
from helpers import PX4  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from replay import CORPUS, Outcome, invoke, load_cases, problems, replay, snapshot  # noqa: E402

COLUMNS = ("exit 0", "exit 2", "exit 1", "hang", "silent acceptance", "files lost", "other")
TIMEOUT_S = 120.0
ROWS: dict[tuple[str, str], collections.Counter] = collections.defaultdict(collections.Counter)
EXAMPLES: list[str] = []        # a few lines naming what went wrong, printed after the table


def record(family: str, cls: str, outcome: Outcome, must_refuse: bool, case: dict | None = None,
           label: str = ""):
    row = ROWS[(family, cls)]
    row["cases"] += 1
    code = outcome.code
    if code is None:
        row["hang"] += 1
    elif code == 0:
        row["exit 0"] += 1
        if must_refuse:
            row["silent acceptance"] += 1
    elif code == 2:
        row["exit 2"] += 1
    elif code == 1:
        row["exit 1"] += 1
    else:
        row["other"] += 1
    if outcome.lost:
        row["files lost"] += 1
    bad = problems(case, outcome) if case is not None else _generic_problems(outcome)
    if code in (0, 2) and [b for b in bad if not b.startswith("exit")]:
        row["other"] += 1
    if (code not in (0, 2) or (must_refuse and code == 0) or bad) and len(EXAMPLES) < 40:
        line = (outcome.stderr.strip().splitlines() or [""])[-1][:160]
        EXAMPLES.append(f"{family} / {cls} {label}: exit {code} {bad} {line}")


def _generic_problems(o: Outcome) -> list[str]:
    case = {"exit": o.code, "stderr": None}
    return problems(case, o) if o.code in (0, 2) else [f"exit {o.code}"]


def run_generated(args: list[str], cwd: Path, scratch: Path) -> Outcome:
    before = snapshot(scratch)
    code, out, err = invoke(args, cwd, TIMEOUT_S)
    after = snapshot(scratch)
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    if code == 0:
        changed = []                       # an accepted input writes its artifacts
    return Outcome(code, out, err, changed)


@contextlib.contextmanager
def no_identify_report():
    mod = importlib.import_module("quadsyn.report.identify_report")
    saved = mod.identify_report
    mod.identify_report = lambda *a, **k: "<html><body>report skipped (benchmark)</body></html>"
    try:
        yield
    finally:
        mod.identify_report = saved


# ---------------------------------------------------------------- the corpus

def corpus():
    for case in load_cases():
        with tempfile.TemporaryDirectory() as d:
            o = replay(case, Path(d), TIMEOUT_S)
        record(case["family"], case["class"], o, case["exit"] == 2, case, case["id"])


# ---------------------------------------------------------------- generated classes

def generated_recipes(n: int):
    """Random corruptions of every shipped recipe through ``quadsyn check`` (written beside the
    original so that relative paths resolve, removed after)."""
    for name, text in sorted(TEXTS.items()):
        for seed in range(n):
            rnd = random.Random(seed)
            bad = text
            for _ in range(rnd.randint(1, 3)):
                bad = corrupt_recipe(bad, rnd)
            path = ROOT / "recipes" / f".fuzz-{name}"
            path.write_text(bad)
            try:
                with tempfile.TemporaryDirectory() as d:
                    o = run_generated(["check", str(path)], Path(d), Path(d))
            finally:
                path.unlink()
            record("recipe", "random corruption (check)", o, False, label=f"{name} {seed}")


def generated_yaml(kind: str, n: int):
    """Random corruptions of the corpus's model.yaml (synthesize --model) or of its
    synthesized kin.yaml (validate --controllers)."""
    shared = CORPUS / "_shared"
    source = shared / ("model.yaml" if kind == "model yaml" else "ctrl/kin.yaml")
    text = source.read_text()
    recipe = (f"name: c\nmodel: {shared / 'model.yaml'}\nsynthesize:\n  controllers:\n"
              "    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}\n"
              "validate:\n  dt: 0.01\n  scenarios:\n    - name: s\n      duration_s: 2\n"
              "      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], "
              "z: [0.5, 0.2, 1], psi: 0}\n      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}\n"
              "      plant: model\n      controllers: [kin]\n")
    for seed in range(n):
        rnd = random.Random(seed)
        bad = text
        for _ in range(rnd.randint(1, 3)):
            bad = corrupt_recipe(bad, rnd)
        with tempfile.TemporaryDirectory() as d:
            d = Path(d)
            (d / "r.yaml").write_text(recipe)
            if kind == "model yaml":
                (d / "m.yaml").write_text(bad)
                args = ["synthesize", "r.yaml", "--model", "m.yaml", "--out", "o"]
            else:
                (d / "ctrl").mkdir()
                (d / "ctrl" / "kin.yaml").write_text(bad)
                (d / "ctrl" / ".quadsyn-stage").write_text((shared / "ctrl" / ".quadsyn-stage")
                                                           .read_text())
                args = ["validate", "r.yaml", "--controllers", "ctrl", "--out", "o"]
            o = run_generated(args, d, d)
        record(kind, "random corruption", o, False, label=str(seed))


def _identify(log_name: str, write, family: str, cls: str, must_refuse: bool, label: str):
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        write(d / log_name)
        (d / "r.yaml").write_text(f"name: c\nidentify:\n  logs: [{log_name}]\n")
        o = run_generated(["identify", "r.yaml", "--out", "o"], d, d)
    record(family, cls, o, must_refuse, label=label)


def _hypothesis(n: int):
    return settings(max_examples=n, deadline=None, database=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))


def generated_csv(n: int):
    @_hypothesis(n)
    @given(data=st.data())
    def one(data):
        text, must = corrupted_csv(data)
        cls = "time unit / order (must refuse)" if must else "cells, columns, degrees, length"
        _identify("log.csv", lambda p: p.write_text(text), "csv", cls, must, "")
    one()


def generated_mat(n: int):
    for enc in sorted(ENCODINGS):
        for var in MAT_VARIABLES:
            d = m100_mat()
            d[var] = ENCODINGS[enc](d[var])
            must = enc in REFUSED_ENCODINGS and var != "t"    # t is unused when dt is there
            _identify("log.mat", lambda p, d=d: sio.savemat(p, d), "mat",
                      f"encoding: {enc}", must, var)
    base = tempfile.NamedTemporaryFile(suffix=".mat", delete=False)
    sio.savemat(base.name, m100_mat(120))
    raw = Path(base.name).read_bytes()
    Path(base.name).unlink()

    @_hypothesis(n)
    @given(data=st.data())
    def one(data):
        bad = damaged(raw, data, 20)
        _identify("log.mat", lambda p: p.write_bytes(bad), "mat", "damaged bytes", False, "")
    one()


def generated_ulog(n: int):
    sources = [(CORPUS / "ulog-valid" / "log.ulg", "damaged bytes (corpus flight)", False)]
    if PX4.is_file():          # the real PX4 log has no setpoints: never identifiable
        sources.append((PX4, "damaged bytes (PX4 log, no setpoints)", True))
    def run(raw: bytes, cls: str, must: bool):
        @_hypothesis(n)
        @given(data=st.data())
        def one(data):
            bad = damaged(raw, data, 30)
            _identify("log.ulg", lambda p: p.write_bytes(bad), "ulog", cls, must, "")
        one()

    for path, cls, must in sources:
        run(path.read_bytes(), cls, must)


# ---------------------------------------------------------------- hypothesis examples per test

def hypothesis_examples() -> list[tuple[str, str, int, int]]:
    """(module, test, parametrized variants, max_examples) of every hypothesis test."""
    out = []
    for path in sorted((ROOT / "tests" / "hostile").glob("test_*.py")):
        mod = importlib.import_module(path.stem)
        for name, fn in sorted(vars(mod).items()):
            cfg = getattr(fn, "_hypothesis_internal_use_settings", None)
            if not name.startswith("test_") or cfg is None:
                continue
            variants = 1
            for mark in getattr(fn, "pytestmark", []):
                if mark.name == "parametrize":
                    variants *= len(mark.args[1])
                if mark.name == "skipif" and mark.args and mark.args[0]:
                    variants = 0
            out.append((path.name, name, variants, cfg.max_examples))
    return out


def print_table():
    head = ("family", "class", "cases") + COLUMNS
    rows = [(f, c, str(r["cases"]), *(str(r[k]) for k in COLUMNS))
            for (f, c), r in sorted(ROWS.items())]
    totals = collections.Counter()
    for r in ROWS.values():
        totals.update(r)
    rows.append(("total", "", str(totals["cases"]), *(str(totals[k]) for k in COLUMNS)))
    widths = [max(len(x[i]) for x in [head, *rows]) for i in range(len(head))]
    fmt = " | ".join(f"{{:{'<' if i < 2 else '>'}{w}}}" for i, w in enumerate(widths))
    print(fmt.format(*head))
    print("-+-".join("-" * w for w in widths))
    for r in rows:
        if r[0] == "total":
            print("-+-".join("-" * w for w in widths))
        print(fmt.format(*r))
    return totals


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--per-class", type=int, default=30,
                    help="generated inputs per recipe / per generated class (default 30)")
    ap.add_argument("--corpus-only", action="store_true")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    corpus()
    t_corpus = time.perf_counter() - t0
    if not a.corpus_only:
        generated_recipes(a.per_class)
        generated_yaml("model yaml", a.per_class)
        generated_yaml("controller yaml", a.per_class)
        with no_identify_report():
            generated_csv(3 * a.per_class)
            generated_mat(a.per_class)
            generated_ulog(a.per_class)
    totals = print_table()
    print(f"\ncorpus {t_corpus:.0f} s, all {time.perf_counter() - t0:.0f} s; goal: 0 exit 1, "
          f"0 hangs, 0 silent acceptances, 0 files lost -> {totals['exit 1']}, "
          f"{totals['hang']}, {totals['silent acceptance']}, {totals['files lost']}")
    if EXAMPLES:
        print("\nwhat went wrong (first 40):")
        for e in EXAMPLES:
            print("  " + e)
    print("\nhypothesis examples per test in tests/hostile/ (from @settings; at most, fewer if "
          "the strategy is exhausted):")
    total = 0
    for module, name, variants, n in hypothesis_examples():
        print(f"  {module}::{name}: {variants} x {n} = {variants * n}")
        total += variants * n
    print(f"  total: {total}")
    return 0 if totals["exit 1"] + totals["hang"] + totals["silent acceptance"] \
        + totals["files lost"] == 0 else 1


if __name__ == "__main__":
    np.seterr(all="ignore")
    sys.exit(main())
