"""``--json``: every command's machine-readable summary on stdout.

:func:`add_json_option` gives every command of the typer app a ``--json`` option (the commands
are wrapped once, after all are defined, so a command added later gets it too).
``quadsyn --json COMMAND ...`` is the same as ``quadsyn COMMAND ... --json``. With it:

- stdout holds exactly one JSON object, written when the command ends: ``command``,
  ``exit_code``, ``ok``, ``written`` (the paths the command wrote, absolute), ``lines`` (what
  it would have printed on stdout), and what the command reports (``recipe``, ``folder``,
  ``metrics``, ``verdict`` ...: :data:`SUMMARIES`, or what the command put in :data:`RESULT`);
- the human lines go to stderr instead, with the progress and the warnings;
- an error still exits with its code (2 for bad input) and prints its one line on stderr, and
  stdout then holds ``{"command": ..., "ok": false, "exit_code": 2, "error": "<the line>"}``:
  a script can always ``json.loads`` stdout, and needs only the exit code to know it failed.
  (A command line typer cannot parse -- an unknown option, a missing argument -- is refused
  before any command runs: exit 2, its usage message on stderr, stdout empty.)
"""

from __future__ import annotations

import functools
import inspect
import json
import sys
from pathlib import Path

import typer

RESULT: dict = {}          # what the running command reports for --json (it may fill it)
GLOBAL = {"json": False}   # ``quadsyn --json COMMAND``: set by the app's callback
JSON = typer.Option(False, "--json", help="Print a machine-readable summary (one JSON object) "
                    "on stdout; the human lines go to stderr.")


class _Lines:
    """A text stream that writes through to ``target`` and keeps the complete lines written."""

    def __init__(self, target, keep=None):
        self.target, self.kept, self._part, self.keep = target, [], "", keep

    def write(self, text: str) -> int:
        self.target.write(text)
        self._part += text
        *done, self._part = self._part.split("\n")
        self.kept += [d for d in done if self.keep is None or self.keep(d)]
        return len(text)

    def flush(self) -> None:
        self.target.flush()

    def isatty(self) -> bool:
        return self.target.isatty()

    def __getattr__(self, name):
        return getattr(self.target, name)


def _is_error(line: str) -> bool:
    return line.startswith(("error: ", "internal error: ", "interrupted", "terminated"))


def add_json_option(app: typer.Typer) -> None:
    """Give every registered command of ``app`` the ``--json`` option."""
    for cmd in app.registered_commands:
        if not getattr(cmd.callback, "_json_wrapped", False):
            name = cmd.name or cmd.callback.__name__.removesuffix("_cmd").replace("_", "-")
            cmd.callback = _wrap(name, cmd.callback)


def _wrap(name: str, fn):
    sig = inspect.signature(fn, eval_str=True)
    param = inspect.Parameter("json_summary", inspect.Parameter.KEYWORD_ONLY, default=JSON,
                              annotation=bool)

    @functools.wraps(fn)
    def command(*args, json_summary: bool = False, **kwargs):
        if not (json_summary or GLOBAL["json"]):
            return fn(*args, **kwargs)
        return run_json(name, fn, kwargs)
    command.__signature__ = sig.replace(parameters=[*sig.parameters.values(), param])
    command.__annotations__ = {**{p.name: p.annotation for p in sig.parameters.values()},
                               "json_summary": bool}
    del command.__wrapped__                 # typer reads the signature above, not fn's
    command._json_wrapped = True
    return command


def run_json(name: str, fn, kwargs: dict):
    """Run command ``fn`` with stdout's lines sent to stderr; print the summary on stdout."""
    real_out, real_err = sys.stdout, sys.stderr
    out = _Lines(real_err)
    err = _Lines(real_err, _is_error)
    RESULT.clear()
    code = 0
    sys.stdout, sys.stderr = out, err
    try:
        fn(**kwargs)
    except typer.Exit as exc:
        code = exc.exit_code
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    finally:
        sys.stdout, sys.stderr = real_out, real_err
    lines = out.kept + ([out._part] if out._part else [])
    doc = {"command": name, "exit_code": code, "ok": code == 0}
    if code == 0:
        try:
            extra = SUMMARIES.get(name, _nothing)(kwargs, lines)
        except Exception as exc:  # the summary is a report: it never fails the command
            extra = {"summary_error": f"{type(exc).__name__}: {exc}"}
        doc["written"] = _wrote(lines)
        doc.update(extra)
        doc.update(RESULT)
    else:
        doc["error"] = err.kept[-1] if err.kept else f"exit code {code}"
    doc["lines"] = lines
    print(json.dumps(_plain(doc), indent=2, allow_nan=False), file=real_out)
    if code:
        raise typer.Exit(code)


def _plain(v):
    """``v`` with paths as strings and non-finite floats as null (JSON has neither)."""
    import math
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, Path):
        return str(v)
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "item") and callable(v.item):          # numpy scalars
        return _plain(v.item())
    return v


def _wrote(lines: list[str]) -> list[str]:
    """The paths of the ``<stage>: wrote <path>`` lines."""
    out = []
    for line in lines:
        head, sep, rest = line.partition(": wrote ")
        if sep and " " not in head:
            out.append(_abs(rest))
    return out


def _abs(path) -> str:
    """``path`` made absolute against the working folder (a script may run from elsewhere)."""
    import os
    return os.path.abspath(path)


def _nothing(kwargs: dict, lines: list[str]) -> dict:
    return {}


def _recipe_name(recipe) -> str | None:
    from .safe_yaml import load_yaml
    try:
        doc = load_yaml(Path(recipe), ValueError)
    except Exception:  # the command read it; a summary that cannot gives no folder
        return None
    return doc.get("name") if isinstance(doc, dict) else None


def _folder(kwargs: dict, stage: str) -> Path | None:
    if kwargs.get("out") is not None:
        return Path(kwargs["out"])
    name = _recipe_name(kwargs["recipe"])
    return None if name is None else Path("runs") / name / stage


def _files(folder: Path, names) -> list[str]:
    return [_abs(folder / n) for n in names if (folder / n).exists()]


def _read_json(path: Path) -> dict:
    return json.loads(path.read_text()) if path.is_file() else {}


def _identify(kwargs: dict, lines: list[str], folder: Path | None = None) -> dict:
    folder = folder or _folder(kwargs, "identify")
    m = _read_json(folder / "metrics.json")
    return {"folder": _abs(folder),
            "written": _files(folder, ("model.yaml", "metrics.json", "report.html")),
            "metrics": {"validation": {k: m.get("validation", {}).get(k)
                                       for k in ("rmse", "fit_percent")}}}


def _synthesize(kwargs: dict, lines: list[str], folder: Path | None = None) -> dict:
    folder = folder or _folder(kwargs, "synthesize")
    files = sorted(folder.glob("*.yaml"))
    return {"folder": _abs(folder), "written": [_abs(p) for p in files],
            "controllers": [p.stem for p in files]}


KEY_METRICS = ("rmse", "steady_rmse", "max_abs_error", "settling_time_s", "diverged",
               "solver_failures", "constraint_violations", "sweep")   # of each flight


def _dotted(d: dict, key: str):
    """``d["a"]["b"]`` for ``key`` "a.b" (metrics' rank_by), or None."""
    for part in str(key).split("."):
        d = d.get(part) if isinstance(d, dict) else None
    return d


def _validate(kwargs: dict, lines: list[str], folder: Path | None = None) -> dict:
    folder = folder or _folder(kwargs, "validate")
    m = _read_json(folder / "metrics.json")
    metrics, verdict = {}, {}
    for scen, entry in m.get("scenarios", {}).items():
        ctrl = entry.get("controllers", {})
        metrics[scen] = {name: {k: v[k] for k in KEY_METRICS if k in v}
                         for name, v in ctrl.items()}
        key = entry.get("rank_by")
        ranked = sorted((_dotted(v, key), name) for name, v in ctrl.items()
                        if isinstance(_dotted(v, key), (int, float)) and not v.get("diverged"))
        verdict[scen] = {"best": ranked[0][1], "by": key, "value": ranked[0][0]} if ranked \
            else {"best": None, "by": key, "value": None}
        verdict[scen]["diverged"] = sorted(n for n, v in ctrl.items() if v.get("diverged"))
    return {"folder": _abs(folder), "metrics": metrics, "verdict": verdict,
            "written": _files(folder, ("metrics.json", "report.html", "draws.csv", "traces"))}


def _run(kwargs: dict, lines: list[str]) -> dict:
    root = Path(kwargs["out"]) if kwargs.get("out") is not None else \
        Path("runs") / str(_recipe_name(kwargs["recipe"]))
    out = {"folder": _abs(root), "stages": {}}
    for stage, fn in (("identify", _identify), ("synthesize", _synthesize),
                      ("validate", _validate)):
        if (root / stage).is_dir():
            out["stages"][stage] = fn(kwargs, lines, root / stage)
    out["written"] = [p for s in out["stages"].values() for p in s["written"]]
    if "validate" in out["stages"]:
        out["verdict"] = out["stages"]["validate"]["verdict"]
    return out


def _export(kwargs: dict, lines: list[str]) -> dict:
    out = Path(kwargs["out"]) if kwargs.get("out") is not None else None
    if out is None:
        return {}
    files = sorted(_abs(p) for p in out.rglob("*") if p.is_file()
                   and not p.name.startswith(".")) if out.is_dir() else \
        [_abs(out)] if out.is_file() else []            # not quadsyn's own marks (.quadsyn-*)
    return {"folder": _abs(out), "written": files}


def _recover(kwargs: dict, lines: list[str]) -> dict:
    return {"verdict": "recovered", "written": []}


def _check(kwargs: dict, lines: list[str]) -> dict:
    return {"verdict": "ok", "written": []}


SUMMARIES = {"identify": _identify, "synthesize": _synthesize, "validate": _validate,
             "run": _run, "export": _export, "recover-law": _recover, "check": _check}
