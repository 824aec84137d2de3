"""Compare two run folders (``quadsyn run --out``) of the same recipe, key by key.

What is compared: the list of files; every ``.json`` and ``.yaml`` artifact (``model.yaml``,
the controller YAMLs, ``metrics.json``, the stage stamps) value by value, skipping the keys
quadsyn names as timing (:data:`TIMING`); every ``.csv`` (traces, draws) column by column,
exactly (the same bytes parsed, NaN equal to NaN). ``manifest.json`` holds the sha256 of files
that carry timings, so only its stages and the names of their outputs are compared; the HTML
reports carry timings and the date and are compared by presence only.

Usage: ``python benchmarks/compare_runs.py RUN_A RUN_B`` (exit 1 when they differ); imported by
``kill_resume.py`` and ``repeat_runs.py``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

# Keys quadsyn writes that hold measured wall-clock time (or the date): the only ones allowed to
# differ between two runs. solve_time_s (and its _mean/_max summaries): controller diagnostics
# (controllers/base.py); step_time_ms: metrics.json (evaluate/metrics.py) and the step-time
# column of a diagnostics frame (sim/result.py); compute_time_s: the linear MPC's terminal-set
# computation (controllers/motor_design.py); date: report headers. The names also match as
# parts of a key: a summary (solve_time_s_mean) or a subsystem's own (x_solve_time_s_max, the
# linear MPC's per-subsystem diagnostics, controllers/linear_mpc.py).
TIMING = ("solve_time_s", "step_time_ms", "compute_time_s", "date")

# Keys skipped as holding a file's path: none since paths inside artifacts are relative to the
# artifact's folder (two run folders side by side write the same paths). Set ("path",) to
# compare artifacts of older quadsyn, which embedded the --out folder.
PATH_KEYS: tuple[str, ...] = ()


def is_timing(key: str) -> bool:
    """True for a key named as timing: one of :data:`TIMING`, alone or as a ``_``-separated part
    of the key (``solve_time_s_mean``, ``x_solve_time_s_max``; not ``settling_time_s``)."""
    return any(f"_{t}_" in f"_{key}_" for t in TIMING)


def _skipped(key: str) -> bool:
    return is_timing(key) or key in PATH_KEYS


def walk(a, b, where: str, out: list[str]) -> None:
    """Append to ``out`` one line per difference between the parsed documents ``a`` and ``b``."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b), key=str):
            if _skipped(str(k)):
                continue
            if k not in a or k not in b:
                out.append(f"{where}.{k}: only in {'B' if k not in a else 'A'}")
                continue
            walk(a[k], b[k], f"{where}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{where}: {len(a)} items != {len(b)} items")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{where}[{i}]", out)
    elif type(a) is not type(b) and not (isinstance(a, (int, float)) and
                                         isinstance(b, (int, float))):
        out.append(f"{where}: {str(a)[:60]!r} != {str(b)[:60]!r}")
    elif isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b):
        return
    elif a != b:
        if isinstance(a, (int, float)) and isinstance(b, (int, float)):
            rel = abs(a - b) / max(abs(a), abs(b), 1e-300)
            out.append(f"{where}: {a!r} != {b!r} (rel {rel:.1e})")
        else:
            out.append(f"{where}: {str(a)[:60]!r} != {str(b)[:60]!r}")


def files(root: Path) -> list[str]:
    """Every file under ``root``, relative, sorted."""
    root = Path(root)
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if not p.is_dir())


def _load(path: Path):
    text = path.read_text()
    return json.loads(text) if path.suffix == ".json" or path.name == ".quadsyn-stage" \
        else yaml.safe_load(text)


def _csv(pa: Path, pb: Path) -> list[str]:
    da, db = pd.read_csv(pa), pd.read_csv(pb)
    keep = [c for c in da.columns if not is_timing(c)]
    if list(da.columns) != list(db.columns) or da.shape != db.shape:
        return [f": columns/shape differ {list(da.columns)[:4]}.. {da.shape} != "
                f"{list(db.columns)[:4]}.. {db.shape}"]
    out = []
    for c in keep:
        x, y = da[c].to_numpy(), db[c].to_numpy()
        if x.dtype.kind == "f" or y.dtype.kind == "f":
            x, y = x.astype(float), y.astype(float)
            same = np.array_equal(x, y, equal_nan=True)
            if not same:
                i = int(np.flatnonzero(~((x == y) | (np.isnan(x) & np.isnan(y))))[0])
                out.append(f".{c}[{i}]: {float(x[i])!r} != {float(y[i])!r} "
                           f"(max abs diff {np.nanmax(np.abs(x - y)):.3g})")
        elif not np.array_equal(x, y):
            out.append(f".{c}: differs")
    return out


def _manifest(pa: Path, pb: Path) -> list[str]:
    a, b = json.loads(pa.read_text()), json.loads(pb.read_text())
    a, b = (d["stages"] if "quadsyn_run" in d else d for d in (a, b))   # or the earlier layout
    shape = [{s: sorted(e.get("outputs") or {}) for s, e in d.items()} for d in (a, b)]
    out: list[str] = []
    walk(shape[0], shape[1], "", out)
    return out


def compare(a: Path, b: Path) -> list[str]:
    """Every difference between run folders ``a`` and ``b``, one line each (empty: equal)."""
    a, b = Path(a), Path(b)
    fa, fb = files(a), files(b)
    out = [f"{f}: only in A" for f in sorted(set(fa) - set(fb))]
    out += [f"{f}: only in B" for f in sorted(set(fb) - set(fa))]
    for rel in sorted(set(fa) & set(fb)):
        pa, pb = a / rel, b / rel
        if pa.name == "manifest.json":
            lines = _manifest(pa, pb)
        elif pa.suffix == ".csv":
            lines = _csv(pa, pb)
        elif pa.suffix in (".json", ".yaml") or pa.name == ".quadsyn-stage":
            lines = []
            walk(_load(pa), _load(pb), "", lines)
        else:
            continue                                  # report pages: timings and the date
        out += [f"{rel}{line if line.startswith(('.', ':', '[')) else ': ' + line}"
                for line in lines]
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: python benchmarks/compare_runs.py RUN_A RUN_B", file=sys.stderr)
        return 2
    diffs = compare(Path(argv[0]), Path(argv[1]))
    for line in diffs[:40]:
        print(line)
    if len(diffs) > 40:
        print(f"... {len(diffs) - 40} more")
    print(f"== {len(diffs)} differences")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
