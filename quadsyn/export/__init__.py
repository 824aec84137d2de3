"""``quadsyn export CONTROLLER_YAML --out DIR``: a controller's step as a self-contained C library.

The folder holds the controller's header (input/output layout and units), its C sources
(CasADi code generation plus a small hand-written wrapper), a ``Makefile`` building
``lib<prefix>.a`` and ``harness`` (replays recorded step inputs, prints the outputs and the step
time) and ``export.json`` (what was exported, the layout, and what was not). Families:

- ``kinematic``, ``dynamic_compensation``, ``flown_law``: the whole step (prediction over the
  delays + law).
- ``lyapunov_nmpc``: see :mod:`quadsyn.export.nmpc`.
- ``linear_mpc``: see :mod:`quadsyn.export.linear_mpc`.
"""

from __future__ import annotations

from pathlib import Path

from ..artifacts import check_output, read_yaml, staged_dir, write_json
from ..controllers import REGISTRY
from ..errors import QuadsynError, RecipeError

EXPORTERS = ("kinematic", "dynamic_compensation", "flown_law", "lyapunov_nmpc", "linear_mpc")


def _build(art: dict, path: Path):
    kind = art.get("type")
    if kind not in EXPORTERS:
        raise RecipeError(f"{path}: type {kind!r} has no C export; exportable: "
                          f"{', '.join(EXPORTERS)}")
    if art.get("period_s") is not None:   # first: the command history is sized by it
        from ..checks import check_float
        from ..controllers.period import PERIOD_RANGE_S, PERIOD_WHY
        check_float(art["period_s"], f"{path}: period_s", minimum=PERIOD_RANGE_S[0],
                    maximum=PERIOD_RANGE_S[1], why=PERIOD_WHY)
    try:
        return REGISTRY[kind].build(art)
    except QuadsynError as exc:                       # e.g. a model with a negative delay
        raise RecipeError(f"{path}: {exc}") from None
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise RecipeError(f"{path}: is not a complete {kind} controller ({type(exc).__name__}: "
                          f"{str(exc)[:80]}); synthesize it again") from None


def export_controller(path: Path, out: Path) -> tuple[Path, dict]:
    """Write the C library of the controller in ``path`` to ``out`` (a folder quadsyn owns)."""
    path, out = Path(path), Path(out)
    target = check_output(out)                          # refused before any work
    if not path.is_file():
        raise RecipeError(f"{path}: " + ("is not a regular file (expected a synthesized "
                                         "controller YAML)" if path.exists() else
                                         "no such controller file"))
    art = read_yaml(path, error=RecipeError)
    ctrl = _build(art, path)
    with staged_dir(target) as tmp:
        if art["type"] in ("kinematic", "dynamic_compensation", "flown_law"):
            from .baseline import export_baseline
            info = export_baseline(art, ctrl, tmp)
        elif art["type"] == "lyapunov_nmpc":
            from .nmpc import export_nmpc
            info = export_nmpc(art, ctrl, tmp)
        else:
            from .linear_mpc import export_linear_mpc
            info = export_linear_mpc(art, ctrl, tmp)
        info = {"controller": art["name"], "type": art["type"], "source": str(path), **info}
        write_json(tmp / "export.json", info)
    return target, info
