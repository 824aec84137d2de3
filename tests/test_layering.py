"""The rooms of quadsyn depend downwards only: every import of every module (function-level ones
included), parsed with ``ast``, goes to a module of the same or a lower layer.

A module imports its own layer freely (controllers and sim use each other); it never imports a
higher one. The table is the real structure of the package (issue 19):

- ``sets`` sits with ``sim`` (a certificate integrates with ``sim.rk4``), not with ``models``;
- ``report`` sits below ``stages``: the stages draw their pages through it (identify and validate
  write report.html), and it reads nothing of the stages or the recipe; scoring it shares with the
  stages lives in ``evaluate``;
- ``quadsyn/__init__.py`` is the public facade and is not checked; ``from quadsyn import
  __version__`` is allowed from anywhere.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "quadsyn"

# lowest first; an entry is a top-level module or subpackage of quadsyn
LAYERS = (
    ("errors", "checks", "spec", "safe_yaml", "artifacts", "progress", "plotting", "_vendor",
     "certificates"),
    ("logs", "models"),
    ("identify", "controllers", "sim", "sets", "evaluate", "export"),
    ("recipe", "scenario", "provenance", "synthetic", "simulate_log_spec"),
    ("report",),
    ("stages",),
    ("cli", "cli_json", "api", "recipe_docs", "__main__"),
)
ANYWHERE = {"__version__"}          # names of quadsyn/__init__.py any module may import

# (importer, imported): why it is tolerated for now. Remove an entry once its import is gone.
ALLOWED: set = set()

LAYER_OF = {name: i for i, names in enumerate(LAYERS) for name in names}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path) -> list[tuple[str, int]]:
    """(imported quadsyn module or name, line) of every import in the file."""
    mod = module_name(path)
    package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if node.module is None or target == "quadsyn":     # from . import x: x a module
                out += [(f"{target}.{a.name}", node.lineno) for a in node.names]
            else:
                out.append((target, node.lineno))
    return [(t, line) for t, line in out if t == "quadsyn" or t.startswith("quadsyn.")]


def room(module: str) -> str:
    return module.split(".")[1]


def violations(edges) -> list[str]:
    """The imports ``(importer, imported, line)`` that go to a higher layer."""
    bad = []
    for src, dst, line in edges:
        if room(dst) in ANYWHERE or (src, dst) in ALLOWED:
            continue
        if LAYER_OF[room(dst)] > LAYER_OF[room(src)]:
            bad.append(f"{src}:{line} imports {dst} (layer {LAYER_OF[room(dst)]} > "
                       f"{LAYER_OF[room(src)]})")
    return bad


def edges():
    for path in sorted(PACKAGE.rglob("*.py")):
        src = module_name(path)
        if src == "quadsyn":                      # the facade: it re-exports from every room
            continue
        for dst, line in imports(path):
            yield src, dst, line


def test_every_module_has_a_layer():
    rooms = {room(module_name(p)) for p in PACKAGE.rglob("*.py") if module_name(p) != "quadsyn"}
    assert rooms - set(LAYER_OF) == set(), "place each new module of quadsyn/ in LAYERS"


def test_no_module_imports_a_higher_layer():
    assert violations(edges()) == []


def test_the_allowed_imports_still_exist():
    """An entry of ALLOWED whose import is gone is removed with it."""
    present = {(s, d) for s, d, _ in edges()}
    assert ALLOWED - present == set()


@pytest.mark.parametrize("edge, upward", [
    (("quadsyn.controllers.motor_design", "quadsyn.report.html", 1), True),
    (("quadsyn.export", "quadsyn.stages.fly", 1), True),
    (("quadsyn.stages.fly", "quadsyn.evaluate.metrics", 1), False),
    (("quadsyn.controllers.rti", "quadsyn.sim.rk4", 1), False),      # the same layer
    (("quadsyn.provenance", "quadsyn.__version__", 1), False),
])
def test_the_check_sees_an_upward_import(edge, upward):
    assert bool(violations([edge])) is upward
