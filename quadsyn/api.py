"""The Python API: the command line's stages as functions, for notebooks and scripts.

Every function here takes paths as ``str`` or :class:`pathlib.Path`, raises a
:class:`~quadsyn.errors.QuadsynError` subclass for bad input (never ``sys.exit``) and writes the
same artifact folders as the command line (default ``runs/<recipe name>/<stage>/`` under the
current folder). quadsyn's modules are imported inside the functions, so ``import quadsyn``
stays cheap and the functions follow the stages wherever they move.

>>> import quadsyn
>>> fit = quadsyn.identify_model(["data/quickstart_flight.csv"], refine="none")   # doctest: +SKIP
>>> fit.stderr["p1"]                                                       # doctest: +SKIP
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import LogError, QuadsynError, RecipeError

if TYPE_CHECKING:                                     # pragma: no cover
    from .controllers.base import Controller
    from .models.velocity import VelocityModel
    from .recipe import Recipe

PathLike = str | os.PathLike


class OptionError(RecipeError, TypeError):
    """An unknown keyword option: the message names it and the closest valid one.

    A :class:`~quadsyn.errors.RecipeError` (so a :class:`~quadsyn.errors.QuadsynError`) and a
    :class:`TypeError`, as Python raises for an unknown keyword argument.
    """


class Identification:
    """What :func:`identify` returns: the model, its standard errors and the fit report.

    Parameters
    ----------
    model : VelocityModel
        The identified model, ready to simulate (``model.f(x, u)``).
    model_doc : dict
        The ``model.yaml`` the identify stage wrote, as a mapping (parameters p1..p18,
        ``stderr``, ``delay_s``, ``stderr_delay_s``, ``sources``, ...).
    metrics : dict
        The stage's ``metrics.json``: ``train`` and ``validation`` free-run RMSE and fit %,
        ``identifiability``, ``baselines``, ``residuals``, ``warnings``, ...
    out : Path or None
        The identify folder holding ``model.yaml``, ``metrics.json`` and ``report.html``; None
        when the artifacts were written to a temporary folder and are gone.
    """

    __slots__ = ("model", "model_doc", "metrics", "out")

    def __init__(self, model, model_doc, metrics, out):
        self.model, self.model_doc, self.metrics, self.out = model, model_doc, metrics, out

    @property
    def params(self) -> dict:
        """The estimated parameters, name -> value (those with a standard error)."""
        return {k: self.model_doc["params"][k] for k in self.stderr}

    @property
    def stderr(self) -> dict:
        """Standard error of every estimated parameter, name -> value (Newey-West)."""
        return dict(self.model_doc.get("stderr") or {})

    @property
    def delay_s(self) -> dict:
        """Input delay per axis (u_l, u_m, u_n, omega) [s]."""
        return dict(self.model_doc["delay_s"])

    @property
    def stderr_delay_s(self) -> dict:
        """Standard error of each axis' input delay [s]."""
        return dict(self.model_doc.get("stderr_delay_s") or {})

    def __repr__(self) -> str:
        val = (self.metrics.get("validation") or {}).get("fit_percent") or {}
        fit = ", ".join(f"{k} {v:.1f} %" for k, v in val.items() if isinstance(v, (int, float)))
        return (f"Identification({self.model_doc.get('structure')}, {len(self.stderr)} "
                f"parameters, validation fit: {fit or 'n/a'}, out={self.out})")


def check_options(function: str, options: dict, valid) -> None:
    """Refuse a keyword of ``options`` that is not in ``valid``, naming the closest valid one.

    Parameters
    ----------
    function : str
        The function's name, for the message.
    options : dict
        The keyword options given.
    valid : iterable of str
        The options the function takes.

    Raises
    ------
    OptionError
        For the first unknown keyword.
    """
    valid = list(valid)
    for key in options:
        if key not in valid:
            import difflib
            close = difflib.get_close_matches(str(key), valid, n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise OptionError(f"{function}() got an unknown keyword option '{key}'{hint}; it "
                              f"takes {', '.join(valid)}")


def _path(value, what: str) -> Path:
    if isinstance(value, (str, os.PathLike)):
        return Path(value)
    raise QuadsynError(f"{what} should be a path (str or Path) but is {type(value).__name__}")


def _recipe(recipe) -> Recipe:
    from .recipe import Recipe
    if isinstance(recipe, Recipe):
        return recipe
    return load_recipe(_path(recipe, "recipe"))


def load_recipe(path: PathLike) -> Recipe:
    """Read and check a recipe file, as every command does before it runs a stage.

    Parameters
    ----------
    path : str or Path
        The recipe YAML file; relative paths inside it resolve against its folder.

    Returns
    -------
    Recipe
        The typed recipe: every section parsed into its spec (``recipe.identify``,
        ``recipe.controllers``, ``recipe.validate``, ...).

    Raises
    ------
    RecipeError
        A key is missing, unknown or of the wrong kind; the message names the file and key.
    """
    from .recipe import load_recipe as load
    return load(_path(path, "path"))


def inspect_log(path: PathLike, fmt: str = "auto") -> dict[str, Any]:
    """What a flight log holds and what identify would read from it, as ``quadsyn inspect``.

    Parameters
    ----------
    path : str or Path
        A CSV, MATLAB .mat (v5 or v7.3), PX4 .ulg, ROS 1 .bag file or a ROS 2 bag folder.
    fmt : {'auto', 'csv', 'mat', 'ulog', 'rosbag'}
        The log's format (auto: from the file name).

    Returns
    -------
    dict
        ``format``, ``kind``, ``duration_s``, ``signals`` (columns, variables or topics with
        their rates), ``time`` (the grid identify uses: median and largest step, gaps),
        ``info``, and ``identify``: the signals it needs with the names found (``needs``),
        those ``missing``, and the ``verdict`` (``reads`` or ``refuses`` with the ``message``).

    Raises
    ------
    LogError
        The file is missing or not a readable log of its format.
    """
    from .logs.inspect import inspect_log as inspect
    return inspect(_path(path, "path"), fmt)


def _is_frame(value) -> bool:
    return hasattr(value, "to_csv") and hasattr(value, "columns")


def _log_files(logs, key: str, folder: Path) -> list[str]:
    """Each log as a file path: a path as given (made absolute), a DataFrame written to a CSV."""
    if isinstance(logs, (str, os.PathLike)) or _is_frame(logs):
        logs = [logs]
    try:
        logs = list(logs)
    except TypeError:
        raise LogError(f"{key} should be a list of log paths or pandas DataFrames but is "
                       f"{type(logs).__name__}") from None
    out = []
    for i, log in enumerate(logs):
        if _is_frame(log):
            frame = log
            if "t" not in frame.columns and getattr(frame.index, "name", None) == "t":
                frame = frame.reset_index()
            path = folder / f"{key}_{i}.csv"
            frame.to_csv(path, index=False)
            out.append(str(path))
        elif isinstance(log, (str, os.PathLike)):
            out.append(str(Path(log).resolve()))
        else:
            raise LogError(f"{key}[{i}] should be a log path or a pandas DataFrame but is "
                           f"{type(log).__name__}")
    return out


def identify_model(logs=None, recipe: PathLike | Recipe | None = None, *,
                   out: PathLike | None = None, **options) -> Identification:
    """Fit the velocity-input model (eq. 20, with per-axis input delays) to flight logs.

    Runs the identify stage (delay search, filtered least squares, output-error refinement,
    Newey-West standard errors, free-run validation) exactly as ``quadsyn identify`` does.

    Parameters
    ----------
    logs : str, Path, pandas.DataFrame or list of them, optional
        Training logs: files (CSV, MATLAB, ULog, ROS bags) or DataFrames with the canonical
        columns (``t, x, y, z, psi``, velocity ``u_l, u_m, u_n, omega`` or ``vx, vy, vz,
        psi_rate``, commands ``u_l_ref, u_m_ref, u_n_ref, omega_ref``; ``columns=`` maps other
        names). A DataFrame is written to a temporary CSV file for the reader, which
        ``model.yaml``'s ``sources`` then names with the sha256 of its contents. Default: the
        recipe's ``identify.logs``.
    recipe : str, Path or Recipe, optional
        A recipe whose ``identify`` section (and ``vehicle`` block) gives the defaults.
    out : str or Path, optional
        Folder for ``model.yaml``, ``metrics.json`` and ``report.html``. Default: with a recipe
        ``runs/<recipe name>/identify/``; without one, a temporary folder removed on return.
    **options
        Keys of a recipe's ``identify`` section, overriding the recipe's: ``validation_logs``
        (paths or DataFrames), ``holdout``, ``format``, ``columns``, ``variables``, ``topics``,
        ``time``, ``structure``, ``filter_lambda``, ``delay``, ``delay_max_s``, ``refine``,
        ``disturbance``, ``estimator``, ``instances``; and ``vehicle`` (``{dx, dy}``).

    Returns
    -------
    Identification
        ``.model`` (a :class:`~quadsyn.models.velocity.VelocityModel`), ``.params`` and
        ``.stderr`` (estimated parameters and their standard errors), ``.delay_s``,
        ``.stderr_delay_s``, ``.metrics`` (the stage's metrics.json), ``.model_doc`` (its
        model.yaml) and ``.out``.

    Raises
    ------
    OptionError
        An unknown keyword option (also a TypeError).
    RecipeError
        An option of the wrong kind or out of range, or neither logs nor a recipe with an
        identify section.
    LogError
        A log that cannot be read or does not hold what identification needs.
    """
    import tempfile

    from .recipe import IdentifyConfig
    check_options("identify_model", options,
                  [k for k in IdentifyConfig.keys() if k != "logs"] + ["vehicle"])
    base = _recipe(recipe) if recipe is not None else None
    if logs is None and (base is None or base.identify is None):
        raise RecipeError("identify_model() needs logs (paths or DataFrames) or a recipe with an "
                          "identify section")
    with tempfile.TemporaryDirectory(prefix="quadsyn-identify-") as tmp:
        tmp = Path(tmp)
        rec = _identify_recipe(base, logs, options, tmp)
        if out is not None:
            target = _path(out, "out")
        elif base is not None:
            from .stages.common import stage_dir
            target = stage_dir(rec, "identify", None)
        else:
            target = tmp / "identify"
        from .artifacts import read_yaml
        from .stages.identify import run_identify
        run_identify(rec, None, target)
        model = read_model(target / "model.yaml")
        doc = read_yaml(target / "model.yaml")
        metrics = read_metrics(target / "metrics.json")
        kept = target if target != tmp / "identify" else None
    return Identification(model, doc, metrics, kept)


def _identify_recipe(base, logs, options: dict, tmp: Path):
    """The recipe identify runs: ``base``'s name, vehicle and identify section, with ``logs``
    and ``options`` in place of the recipe's (and a minimal recipe written to ``tmp`` when there
    is no ``base``)."""
    from .recipe import _recipe as parse
    options = dict(options)
    if "validation_logs" in options:
        options["validation_logs"] = _log_files(options["validation_logs"], "validation_logs",
                                                tmp)
    if base is not None:
        data = {k: base.raw[k] for k in ("name", "vehicle") if k in base.raw}
        section = dict(base.raw.get("identify") or {})
        path, label = base.path, str(base.path)
    else:
        data, section = {"name": "identify"}, {}
        path, label = tmp / "recipe.yaml", "identify_model()"
    if "vehicle" in options:
        data["vehicle"] = options.pop("vehicle")
    if logs is not None:
        section["logs"] = _log_files(logs, "logs", tmp)
    section.update(options)
    data["identify"] = section
    if base is None:
        from .artifacts import write_yaml
        write_yaml(path, data)                     # the provenance of the report names it
    try:
        return parse(Path(path), data)
    except QuadsynError as exc:
        raise type(exc)(f"{label}: {exc}") from None


def synthesize(recipe: PathLike | Recipe, model: PathLike | None = None,
               out: PathLike | None = None) -> Path:
    """Synthesize and certify every controller of a recipe; one YAML per controller.

    Parameters
    ----------
    recipe : str, Path or Recipe
        The recipe (its ``synthesize.controllers``).
    model : str or Path, optional
        The ``model.yaml`` velocity-level controllers are built on. Default: the recipe's
        ``model`` key, else identify's output beside ``out`` (``runs/<recipe name>/identify``).
    out : str or Path, optional
        Folder for the controller files. Default ``runs/<recipe name>/synthesize/``.

    Returns
    -------
    Path
        The folder written, holding ``<controller name>.yaml`` per controller.

    Raises
    ------
    RecipeError
        A recipe without controllers, or a velocity-level controller without a model.
    SynthesisError
        A controller whose synthesis fails (a lemma or condition does not hold).
    OutputError
        ``out`` is a folder quadsyn may not write.
    """
    from .stages.synthesize import run_synthesize
    rec = _recipe(recipe)
    return run_synthesize(rec, None if model is None else _path(model, "model"),
                          None if out is None else _path(out, "out"))


def _sweep_args(backend: str, scheduler: str | None, runs, connect_timeout=10.0,
                allow_failed=0) -> None:
    import math
    if isinstance(connect_timeout, bool) or not isinstance(connect_timeout, (int, float)) or \
            not (math.isfinite(connect_timeout) and 0 < connect_timeout <= 3600):
        raise RecipeError(f"connect_timeout should be seconds in (0, 3600] but is "
                          f"{connect_timeout!r}")
    if isinstance(allow_failed, bool) or not isinstance(allow_failed, int) or allow_failed < 0:
        raise RecipeError(f"allow_failed_draws should be a non-negative integer but is "
                          f"{allow_failed!r}")
    if runs is not None and (isinstance(runs, bool) or not isinstance(runs, int) or runs < 1):
        raise RecipeError(f"runs should be a positive integer but is {runs!r}")
    from .sim.sweep import BACKENDS
    if backend not in BACKENDS:
        raise RecipeError(f"backend should be one of {', '.join(BACKENDS)} but is {backend!r}")
    if scheduler is not None and backend != "dask":
        raise RecipeError("scheduler applies to backend 'dask' only")


def validate(recipe: PathLike | Recipe, controllers: PathLike | None = None,
             out: PathLike | None = None, runs: int | None = None, backend: str = "local",
             scheduler: str | None = None, *, connect_timeout: float = 10.0,
             allow_failed_draws: int = 0) -> tuple[Path, dict]:
    """Fly every scenario x controller of a recipe in closed loop; write metrics and report.

    Parameters
    ----------
    recipe : str, Path or Recipe
        The recipe (its ``validate`` section).
    controllers : str or Path, optional
        Folder of synthesized controllers. Default: ``synthesize`` beside ``out``
        (``runs/<recipe name>/synthesize/``).
    out : str or Path, optional
        Folder for ``metrics.json``, ``traces/`` and ``report.html``. Default
        ``runs/<recipe name>/validate/``.
    runs : int, optional
        Monte Carlo draws per scenario x controller (default ``validate.sweep.runs``; no sweep
        without one).
    backend : {'local', 'dask', 'serial'}
        Where sweep draws run: a process pool, Dask, or this process.
    scheduler : str, optional
        Address of a running Dask scheduler (``backend='dask'``), e.g.
        ``distributed.LocalCluster().scheduler_address``; without it Dask starts a local
        cluster.
    connect_timeout : float
        Seconds to connect to ``scheduler`` and see a worker there (before any flight).
    allow_failed_draws : int
        Sweep draws that may fail without raising :class:`DrawsFailed`.

    Returns
    -------
    out : Path
        The folder written.
    metrics : dict
        Its ``metrics.json``: ``metrics['scenarios'][scenario]['controllers'][name]['rmse']``
        and the other keys of DESIGN.md.

    Raises
    ------
    RecipeError
        A recipe without a validate section, a controller not synthesized, a bad backend or
        number of runs.
    OutputError
        ``out`` is a folder quadsyn may not write.
    ClusterError
        ``scheduler`` cannot run the sweep (no answer, no workers, other versions).
    DrawsFailed
        More than ``allow_failed_draws`` draws failed (everything is written first).
    """
    from .stages.validate import run_validate
    rec = _recipe(recipe)
    _sweep_args(backend, scheduler, runs, connect_timeout, allow_failed_draws)
    target = run_validate(rec, None if controllers is None else _path(controllers, "controllers"),
                          None if out is None else _path(out, "out"), runs, backend, scheduler,
                          connect_timeout=connect_timeout,
                          allow_failed_draws=allow_failed_draws)
    return target, read_metrics(target / "metrics.json")


def run(recipe: PathLike | Recipe, out: PathLike | None = None, *, force: bool = False,
        runs: int | None = None, backend: str = "local", scheduler: str | None = None,
        connect_timeout: float = 10.0, allow_failed_draws: int = 0) -> Path:
    """Run identify (if the recipe has it), synthesize and validate, as ``quadsyn run``.

    Stages whose inputs and outputs are unchanged since the last run (``manifest.json``) are
    skipped.

    Parameters
    ----------
    recipe : str, Path or Recipe
        The recipe.
    out : str or Path, optional
        The run folder holding ``identify/``, ``synthesize/``, ``validate/`` and
        ``manifest.json``. Default ``runs/<recipe name>/``.
    force : bool
        Run every stage even when it is up to date.
    runs : int, optional
        Monte Carlo draws per scenario x controller, as for :func:`validate`.
    backend : {'local', 'dask', 'serial'}
        Where sweep draws run, as for :func:`validate`.
    scheduler : str, optional
        Address of a running Dask scheduler, as for :func:`validate`.
    connect_timeout : float
        As for :func:`validate`.
    allow_failed_draws : int
        As for :func:`validate`.

    Returns
    -------
    Path
        The run folder.

    Raises
    ------
    QuadsynError
        Bad input to any stage (its subclasses name the file and key).
    """
    from .scenario import check_work
    from .stages.run import run_all
    rec = _recipe(recipe)
    _sweep_args(backend, scheduler, runs, connect_timeout, allow_failed_draws)
    check_work(rec.validate, runs, "runs")            # before identify and synthesize
    root = _path(out, "out") if out is not None else Path("runs") / rec.name
    for _line in run_all(rec, root, force, runs, backend, scheduler,
                         connect_timeout=connect_timeout, allow_failed_draws=allow_failed_draws):
        pass
    return root


def read_model(path: PathLike) -> VelocityModel:
    """Read and check a ``model.yaml`` (identify's output).

    Parameters
    ----------
    path : str or Path
        The ``model.yaml``, or the identify folder holding it.

    Returns
    -------
    VelocityModel
        The model, ready to simulate: ``model.f(x, u)``, ``model.params``, ``model.delay_s``.

    Raises
    ------
    ModelError
        The file is missing, malformed, or its inertia matrix is singular.
    """
    from .stages.common import load_model
    path = _path(path, "path")
    if path.is_dir():
        path = path / "model.yaml"
    return load_model(path)


def read_controller(path: PathLike) -> Controller:
    """Build the ready controller of a synthesized controller YAML, as validate does.

    Parameters
    ----------
    path : str or Path
        A ``<controller name>.yaml`` written by :func:`synthesize`.

    Returns
    -------
    Controller
        A callable ``u = ctrl(t, x, ref)`` with ``reset()``, ``name``, ``level``, ``period``
        and ``diagnostics``; ``ref`` a :class:`quadsyn.sim.references.Reference`.

    Raises
    ------
    RecipeError
        The file is missing, is not a controller, or cannot be built (a key missing, a value
        of the wrong kind or shape, a control period out of range).
    """
    from .controllers.artifact import build_controller
    from .controllers.artifact import read_controller as read
    path = _path(path, "path")
    if not path.is_file():
        raise RecipeError(f"{path}: " + ("is not a regular file (expected a synthesized "
                                         "controller YAML)" if path.exists() else
                                         "no such controller file"))
    doc = read(path, error=RecipeError)      # checked by its family's artifact spec
    return build_controller(str(doc.get("name") or path.stem), doc, where=str(path))


def read_metrics(path: PathLike) -> dict:
    """Read a stage's ``metrics.json`` (validate's or identify's).

    Parameters
    ----------
    path : str or Path
        The ``metrics.json``, a stage folder holding it, or a run folder (its
        ``validate/metrics.json``).

    Returns
    -------
    dict
        The metrics as written.

    Raises
    ------
    QuadsynError
        The file is missing or is not a JSON mapping.
    """
    import json
    path = _path(path, "path")
    if path.is_dir():
        path = path / "metrics.json" if (path / "metrics.json").is_file() else \
            path / "validate" / "metrics.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise QuadsynError(f"{path}: no such metrics file") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise QuadsynError(f"{path}: is not a readable JSON file ({str(exc)[:80]})") from None
    if not isinstance(data, dict):
        raise QuadsynError(f"{path}: should hold a JSON mapping")
    return data


def export_controller(controller_yaml: PathLike, out: PathLike) -> tuple[Path, dict[str, Any]]:
    """Write a controller's step as a self-contained C library, as ``quadsyn export``.

    Parameters
    ----------
    controller_yaml : str or Path
        A synthesized controller YAML (``kinematic``, ``dynamic_compensation``, ``flown_law``,
        ``lyapunov_nmpc``, ``linear_mpc``).
    out : str or Path
        Folder for the library (created; quadsyn replaces only a folder it wrote).

    Returns
    -------
    out : Path
        The folder written (header, sources, ``Makefile``, harness, ``export.json``).
    info : dict
        What ``export.json`` holds: the controller, its type, the C prefix, the layout.

    Raises
    ------
    RecipeError
        The file is missing, is not a controller, or its type has no C export.
    OutputError
        ``out`` is a folder quadsyn may not write.
    """
    from .export import export_controller as export
    return export(_path(controller_yaml, "controller_yaml"), _path(out, "out"))
