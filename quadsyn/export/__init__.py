"""``quadsyn export CONTROLLER_YAML --out DIR``: a controller's step as a self-contained C library.

The folder holds the controller's header (``extern "C"``; sizes, status codes, the step's
arrays and their units), its C sources (CasADi code generation plus a hand-written wrapper; DAQP,
every name prefixed, for the MPCs), the harness with the Python controller's recorded steps, a
PX4-style C++ caller, a ``Makefile`` (``make test``: the recorded check, the heap calls of the
steps, the example), a ``README.md`` and ``export.json`` (what was exported, the layout, and
what was not). Families:

- ``kinematic``, ``dynamic_compensation``, ``flown_law``: the whole step (prediction over the
  delays + law), :mod:`quadsyn.export.baseline`.
- ``lyapunov_nmpc``: see :mod:`quadsyn.export.nmpc`.
- ``linear_mpc``: see :mod:`quadsyn.export.linear_mpc`.

Shared parts: :mod:`.c_files` (code generation, prefixes), :mod:`.daqp_copy` (the prefixed DAQP
copy), :mod:`.harness` (harness, example, Makefile, test data, README).
"""

from __future__ import annotations

from pathlib import Path

from ..artifacts import check_output, read_yaml, staged_dir, write_json
from ..controllers import REGISTRY
from ..controllers.artifact import artifact_family, build_controller, read_controller
from ..errors import RecipeError
from .c_files import non_finite_constants


def exportable() -> list[str]:
    """The families with an ``export`` hook."""
    return sorted(t for t, f in REGISTRY.items() if f.export is not None)


def _exportable(art: dict, path: Path):
    family = artifact_family(art, str(path))
    if family.export is None:
        raise RecipeError(f"{path}: type {family.type!r} has no C export; exportable: "
                          f"{', '.join(exportable())}")
    return family


def _build(art: dict, path: Path):
    return _exportable(art, path), build_controller(str(art.get("name")), art, str(path))


def export_controller(path: Path, out: Path) -> tuple[Path, dict]:
    """Write the C library of the controller in ``path`` to ``out`` (a folder quadsyn owns)."""
    path, out = Path(path), Path(out)
    target = check_output(out)                          # refused before any work
    if not path.is_file():
        raise RecipeError(f"{path}: " + ("is not a regular file (expected a synthesized "
                                         "controller YAML)" if path.exists() else
                                         "no such controller file"))
    _exportable(read_yaml(path, error=RecipeError), path)   # a family without C: say so first
    art = read_controller(path)                        # checked as every reader does
    family, ctrl = _build(art, path)
    with staged_dir(target) as tmp:
        info = family.export(art, ctrl, tmp)
        bad = non_finite_constants(tmp)
        if bad:
            raise RecipeError(f"{path}: its C step would hold a non-finite constant (NaN or "
                              f"infinity, in {bad[0]}); the controller's values are out of "
                              "range: synthesize it again")
        info = {"controller": art["name"], "type": art["type"], "source": str(path), **info}
        write_json(tmp / "export.json", info)
    return target, info
