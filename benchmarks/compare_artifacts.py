"""Compare the artifacts of two run folders: does a change leave every result as it was?

    python benchmarks/compare_artifacts.py BEFORE AFTER [--ignore-key format ...]

Every ``*.yaml`` and ``*.json`` is compared as data: numbers exactly, except the keys that hold
wall-clock figures (solve and step times, dates, the git commit; :data:`TIMING`) and the keys
given with ``--ignore-key`` (e.g. ``format``, a key the change adds); ``--replace OLD=NEW``
rewrites BEFORE's text first (the two source trees' folder names in recorded paths). Every trace
``traces/*.csv`` and ``draws.csv`` is compared cell by cell, exactly, except its timing columns.
Reports (``*.html``) are not compared (they carry the date and timings as text). Prints one
line per file that differs (the first differing key path) and a summary; exit 1 when any does.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import pandas as pd
import yaml

TIMING = ("solve_time", "step_time", "compute_time", "wall", "date", "git_commit", "elapsed",
          "duration_ms", "timing", "compile")


def _timing(key: str) -> bool:
    k = str(key).lower()
    return any(t in k for t in TIMING)


def first_difference(a, b, path="", ignore=()) -> str | None:
    """The key path of the first difference between ``a`` and ``b`` (None: equal)."""
    if isinstance(a, dict) and isinstance(b, dict):
        keys = [k for k in dict.fromkeys([*a, *b]) if not _timing(k) and k not in ignore]
        for k in keys:
            if (k in a) != (k in b):
                return f"{path}.{k} (only in {'before' if k in a else 'after'})"
            d = first_difference(a[k], b[k], f"{path}.{k}", ignore)
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path} (length {len(a)} vs {len(b)})"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{path}[{i}]", ignore)
            if d:
                return d
        return None
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return None
    return None if a == b else f"{path} ({str(a)[:40]} vs {str(b)[:40]})"


def _load(p: Path, replace=()):
    text = p.read_text()
    for old, new in replace:            # e.g. the two source trees' folder names
        text = text.replace(old, new)
    return json.loads(text) if p.suffix == ".json" else yaml.safe_load(text)


def compare_csv(a: Path, b: Path) -> str | None:
    x, y = pd.read_csv(a), pd.read_csv(b)
    cols = [c for c in x.columns if not _timing(c)]
    if list(cols) != [c for c in y.columns if not _timing(c)]:
        return "columns differ"
    if x.shape[0] != y.shape[0]:
        return f"rows {x.shape[0]} vs {y.shape[0]}"
    for c in cols:
        if not x[c].equals(y[c]):
            i = int((x[c] != y[c]).to_numpy().argmax())
            return f"column {c} row {i} ({x[c].iloc[i]} vs {y[c].iloc[i]})"
    return None


def compare(before: Path, after: Path, ignore=(), replace=()) -> tuple[int, list[str]]:
    """(files compared, lines naming each difference)."""
    out, n = [], 0
    files = sorted({p.relative_to(before) for p in before.rglob("*") if p.is_file()}
                   | {p.relative_to(after) for p in after.rglob("*") if p.is_file()})
    for rel in files:
        a, b = before / rel, after / rel
        if rel.suffix == ".html" or rel.suffix == ".log":
            continue
        if not a.is_file() or not b.is_file():
            out.append(f"{rel}: only in {'before' if a.is_file() else 'after'}")
            continue
        n += 1
        if rel.suffix in (".yaml", ".json"):
            d = first_difference(_load(a, replace), _load(b), "", set(ignore))
        elif rel.suffix == ".csv":
            d = compare_csv(a, b)
        else:
            d = None if a.read_bytes() == b.read_bytes() else "bytes differ"
        if d:
            out.append(f"{rel}: {d}")
    return n, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--ignore-key", action="append", default=[])
    ap.add_argument("--replace", action="append", default=[], metavar="OLD=NEW",
                    help="replace OLD by NEW in BEFORE's YAML/JSON text (two trees' paths)")
    args = ap.parse_args(argv)
    pairs = [tuple(r.split("=", 1)) for r in args.replace]
    n, diffs = compare(args.before, args.after, args.ignore_key, pairs)
    for line in diffs:
        print(line)
    print(f"{n} files compared, {len(diffs)} differ (ignored keys: timing"
          f"{', ' + ', '.join(args.ignore_key) if args.ignore_key else ''})")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
