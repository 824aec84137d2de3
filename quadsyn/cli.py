"""The command line: each command parses its arguments, loads the recipe and calls one stage."""

from __future__ import annotations

import os
import signal
import sys
import warnings
from pathlib import Path

import typer

from .errors import QuadsynError

app = typer.Typer(no_args_is_help=True, pretty_exceptions_enable=False,
                  help="quadsyn: flight logs -> identified model -> controllers -> validation. "
                  "Every command takes --json (one JSON summary on stdout).")

RECIPE = typer.Argument(..., help="The recipe YAML file describing the pipeline.")
OUT = typer.Option(None, "--out", help="Folder for this stage's artifacts "
                   "(default runs/<recipe name>/<stage>/).")
RUNS = typer.Option(None, "--runs", min=1, help="Monte Carlo draws per scenario x controller "
                    "(default: validate.sweep.runs; none without a sweep).")
BACKEND = typer.Option("local", "--backend", help="Where sweep draws run: local (a process "
                       "pool), dask (a dask.distributed LocalCluster or --scheduler), serial.")
SCHEDULER = typer.Option(None, "--scheduler", help="Address of a running Dask scheduler "
                         "(with --backend dask).")


CONNECT_TIMEOUT = typer.Option(10.0, "--connect-timeout", metavar="SECONDS",
                               help="Seconds to connect to --scheduler and see a worker there, "
                               "before any flight; past it exit 2 naming the address.")
ALLOW_FAILED = typer.Option(0, "--allow-failed-draws", metavar="N", min=0,
                            help="Sweep draws that may fail with exit 0 (default 0: any failed "
                            "draw is exit 3, once every artifact is written).")


def _sweep_args(backend: str, scheduler: str | None, connect_timeout: float = 10.0) -> None:
    import math

    from .sim.sweep import BACKENDS
    if backend not in BACKENDS:
        raise QuadsynError(f"--backend should be one of {', '.join(BACKENDS)} but is {backend!r}")
    if scheduler is not None and backend != "dask":
        raise QuadsynError("--scheduler applies to --backend dask only")
    if not (math.isfinite(connect_timeout) and 0 < connect_timeout <= 3600):
        raise QuadsynError(f"--connect-timeout should be seconds in (0, 3600] but is "
                           f"{connect_timeout!r}")


QUIET = typer.Option(False, "--quiet", "-q", help="No progress on stderr (for scripts); the "
                     "result lines and errors are still printed.")
_options = {"quiet": False, "progress": False}


def _show_version(value: bool) -> None:
    if value:
        from . import __version__
        print(f"quadsyn {__version__}")
        raise typer.Exit()


@app.callback()
def _main_options(quiet: bool = QUIET,
                  show: bool = typer.Option(False, "--progress", help="Progress as plain lines "
                                            "on stderr even when it is not a terminal (on a "
                                            "terminal it is shown as bars anyway)."),
                  version: bool = typer.Option(False, "--version", is_eager=True,
                                               callback=_show_version,
                                               help="Print quadsyn's version and exit."),
                  json_summary: bool = typer.Option(False, "--json", help="As the command's "
                                                    "--json: one JSON summary on stdout.")):
    """quadsyn: flight logs -> identified model -> controllers -> validation."""
    from .cli_json import GLOBAL
    _options["quiet"], _options["progress"] = quiet, show
    GLOBAL["json"] = json_summary


def _show_warning(message, category, filename, lineno, file=None, line=None):
    try:                            # a warning never aborts a stage, wherever stderr went
        print(f"warning: {message}", file=sys.stderr)
    except (OSError, ValueError):
        pass


LONG_WORD = 120     # a path or value in an error message longer than this is shown elided


def one_line(message: str) -> str:
    """``message`` on one line, each word (a path, a quoted value) longer than ``LONG_WORD``
    characters cut to its head and tail: an error never quotes a value longer than a line."""
    words = message.replace("\r", " ").replace("\n", " ").split(" ")
    return " ".join(w if len(w) <= LONG_WORD else f"{w[:60]}...{w[-40:]}" for w in words)


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``), raised as an interrupt so that a stage cleans up as on Ctrl-C."""


def _on_sigterm(signum, frame):
    raise Terminated


def _writer(folder: Path):
    """The one-writer lock of the folder a command writes into (quadsyn.artifacts.writer_lock):
    taken before any work, so that a second writer is refused at once, naming the first."""
    from .artifacts import writer_lock
    return writer_lock(folder)


def _guard(fn, *args, quiet: bool = False):
    """Run a stage: bad input -> exit 2 with one line; anything else -> exit 1. Progress goes
    to stderr when it is a terminal (or with ``--progress``), never with ``--quiet``; a script
    reading stderr sees only warnings and the one error line."""
    warnings.showwarning = _show_warning
    from . import progress
    show = not (quiet or _options["quiet"]) and (_options["progress"] or sys.stderr.isatty())
    progress.install(progress.Reporter() if show else None)
    try:
        signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:              # not the main thread (an embedding host): keep its handler
        pass
    try:
        return fn(*args)
    except QuadsynError as exc:     # bad input: 2; failed sweep draws (DrawsFailed): 3
        print(f"error: {one_line(str(exc))}", file=sys.stderr)
        raise typer.Exit(getattr(exc, "exit_code", 2)) from None
    except typer.Exit:
        raise
    except KeyboardInterrupt as exc:
        term = isinstance(exc, Terminated)
        print(f"{'terminated' if term else 'interrupted'}: the stage under way wrote nothing; "
              "finished stages are kept", file=sys.stderr)
        raise typer.Exit(128 + (signal.SIGTERM if term else signal.SIGINT)) from None
    except Exception as exc:  # an internal error: still one line, but exit code 1
        if isinstance(exc, OSError) and not isinstance(exc, BrokenPipeError):
            # the machine refused (disk full, permissions, ...): the user's to fix, exit 2
            from .errors import environment_fault
            print(f"error: {one_line(str(environment_fault(exc, 'read or write it')))}",
                  file=sys.stderr)
            raise typer.Exit(2) from None
        print(f"internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        raise typer.Exit(1) from None


@app.command("simulate-log")
def simulate_log_cmd(recipe: Path = RECIPE,
                     out: Path | None = typer.Option(None, "--out", help="The CSV log to write "
                                                     "(default: simulate_log.out)."),
                     force: bool = typer.Option(False, "--force",
                                                help="Replace the log if the file exists.")):
    """Fly the recipe's scripted excitation on its plant; write a canonical CSV flight log."""
    def stage():
        from .recipe import load_recipe
        from .stages.simulate_log import run_simulate_log
        target = run_simulate_log(load_recipe(recipe, simulate_log_only=True), out, force=force)
        print(f"simulate-log: wrote {target}")
    _guard(stage)


@app.command("identify")
def identify_cmd(recipe: Path = RECIPE,
                 log: list[Path] | None = typer.Option(
                     None, "--log", help="A training log to use instead of the recipe's "
                     "identify.logs (repeat for several)."),
                 out: Path | None = OUT, quiet: bool = QUIET):
    """Fit the velocity-input model (eq. 20, with input delays) to flight logs."""
    def stage():
        from .recipe import load_recipe
        from .stages.common import stage_dir
        from .stages.identify import run_identify
        r = load_recipe(recipe, log)
        with _writer(stage_dir(r, "identify", out).parent):
            target = run_identify(r, log, out)
        print(f"identify: wrote model.yaml, metrics.json and {target / 'report.html'}")
    _guard(stage, quiet=quiet)


@app.command("synthesize")
def synthesize_cmd(recipe: Path = RECIPE,
                   model: Path | None = typer.Option(
                       None, "--model", help="model.yaml to build velocity-level controllers on "
                       "(default: the recipe's model key, else identify's output)."),
                   out: Path | None = OUT, quiet: bool = QUIET):
    """Build every controller of the recipe and certify it; one YAML per controller."""
    def stage():
        from .recipe import load_recipe
        from .stages.common import stage_dir
        from .stages.run import stage_summary
        from .stages.synthesize import run_synthesize
        r = load_recipe(recipe)
        with _writer(stage_dir(r, "synthesize", out).parent):
            target = run_synthesize(r, model, out)
        print(f"synthesize: wrote {stage_summary('synthesize', target)}")
    _guard(stage, quiet=quiet)


@app.command("validate")
def validate_cmd(recipe: Path = RECIPE,
                 controllers: Path | None = typer.Option(
                     None, "--controllers", help="Folder of synthesized controllers "
                     "(default runs/<recipe name>/synthesize/)."),
                 out: Path | None = OUT, runs: int | None = RUNS, backend: str = BACKEND,
                 scheduler: str | None = SCHEDULER, connect_timeout: float = CONNECT_TIMEOUT,
                 allow_failed_draws: int = ALLOW_FAILED, quiet: bool = QUIET):
    """Fly every scenario x controller in closed-loop RK4 simulation; write metrics and report."""
    def stage():
        from .recipe import load_recipe
        from .stages.common import stage_dir
        from .stages.validate import run_validate
        _sweep_args(backend, scheduler, connect_timeout)
        r = load_recipe(recipe)
        with _writer(stage_dir(r, "validate", out).parent):
            target = run_validate(r, controllers, out, runs, backend, scheduler,
                                  connect_timeout=connect_timeout,
                                  allow_failed_draws=allow_failed_draws)
        print(f"validate: wrote metrics.json, traces/ and {target / 'report.html'}")
    _guard(stage, quiet=quiet)


@app.command("run")
def run_cmd(recipe: Path = RECIPE,
            out: Path | None = typer.Option(None, "--out", help="Folder holding the stage "
                                               "folders (default runs/<recipe name>/)."),
            force: bool = typer.Option(False, "--force", help="Run every stage even if its "
                                       "artifacts are up to date."),
            runs: int | None = RUNS, backend: str = BACKEND, scheduler: str | None = SCHEDULER,
            connect_timeout: float = CONNECT_TIMEOUT, allow_failed_draws: int = ALLOW_FAILED,
            quiet: bool = QUIET):
    """Run identify (if the recipe has it), synthesize and validate in order."""
    def stage():
        from .recipe import load_recipe
        from .scenario import check_work
        from .stages.run import run_all
        _sweep_args(backend, scheduler, connect_timeout)
        rec = load_recipe(recipe)
        check_work(rec.validate, runs, "--runs")          # before identify and synthesize
        for line in run_all(rec, out, force, runs, backend, scheduler,
                            connect_timeout=connect_timeout,
                            allow_failed_draws=allow_failed_draws):
            print(line, flush=True)
    _guard(stage, quiet=quiet)


@app.command("report")
def report_cmd(run_dirs: list[Path] = typer.Argument(..., help="Run folders (runs/<name>/ or "
                                                     "their validate/ folder)."),
               out: Path = typer.Option(Path("report-compare.html"), "--out", help="The "
                                        "side-by-side page, when several runs are given "
                                        "(an existing file only if quadsyn report wrote it)."),
               quiet: bool = QUIET):
    """Rebuild each run's validate/report.html from its artifacts; compare runs side by side."""
    def stage():
        from contextlib import ExitStack

        from .report.rebuild import check_compare_out, compare, rebuild, validate_folder
        from .stages.validate import report_date
        date = report_date()
        with ExitStack() as locks:          # every folder written into, before any page
            if len(run_dirs) > 1:
                check_compare_out(out)      # refused before any page is redrawn
                locks.enter_context(_writer(out.parent))
            for d in run_dirs:
                locks.enter_context(_writer(validate_folder(d).parent))
            for d in run_dirs:
                print(f"report: wrote {rebuild(d, date)}", flush=True)
            if len(run_dirs) > 1:
                print(f"report: wrote {compare(run_dirs, out, date)}")
    _guard(stage, quiet=quiet)


@app.command("check")
def check_cmd(recipe: Path = RECIPE):
    """Parse and check the whole recipe (keys, values, cross-references, files) and look inside
    the logs identify reads (the columns, variables or topics it needs); run nothing."""
    def stage():
        from .cli_json import RESULT
        from .logs.inspect import check_entry
        from .recipe import load_recipe
        r = load_recipe(recipe)
        entries = (*r.identify.log_entries, *r.identify.validation_entries) \
            if r.identify is not None else ()
        for e in entries:
            check_entry(e)
        n = len(r.validate.scenarios) if r.validate is not None else 0
        RESULT.update(recipe=os.path.abspath(recipe),
                      controllers=[c.name for c in r.controllers],
                      scenarios=[s.name for s in r.validate.scenarios] if r.validate else [],
                      logs=[os.path.abspath(e.path) for e in entries])
        print(f"{recipe}: ok ({len(r.controllers)} controllers, {n} scenarios)")
    _guard(stage)


@app.command("inspect")
def inspect_cmd(log: Path = typer.Argument(..., help="A flight log: CSV, MATLAB .mat (v5 or "
                                           "v7.3), PX4 .ulg, ROS 1 .bag or a ROS 2 bag folder."),
                fmt: str = typer.Option("auto", "--format", help="The log's format: auto "
                                        "(from the name), csv, mat, ulog or rosbag.")):
    """Show what a log holds (signals or topics, duration, rates, gaps) and what identify would
    read from it or miss; write nothing."""
    def stage():
        from .cli_json import RESULT
        from .logs.inspect import inspect_log, render
        from .logs.readers import FORMATS
        if fmt not in FORMATS:
            raise QuadsynError(f"--format should be one of {', '.join(FORMATS)} but is {fmt!r}")
        summary = inspect_log(log, fmt)
        RESULT.update(summary, verdict=summary["identify"]["verdict"])
        for line in render(summary):
            print(line)
    _guard(stage)


@app.command("recover-law")
def recover_law_cmd(recipe: Path = RECIPE,
                    name: str | None = typer.Option(None, "--name", help="The flown_law "
                                                    "controller to recover (default: all).")):
    """Recover the law of each flown_law controller's log and print it; write nothing (exit
    code 2 when a law is not recovered)."""
    def stage():
        from .controllers.flown_law import recover
        from .recipe import load_recipe
        r = load_recipe(recipe)
        entries = [c for c in r.controllers if c.type == "flown_law"
                   and (name is None or c.name == name)]
        if not entries:
            raise QuadsynError(f"{recipe}: has no flown_law controller"
                               + (f" named '{name}'" if name else ""))
        for entry in entries:
            for line in recover(entry.spec, entry.key, print_lines=True):
                print(line, flush=True)
    _guard(stage)


@app.command("export")
def export_cmd(controller: Path = typer.Argument(..., help="A synthesized controller YAML, or "
                                                "a model.yaml (with --format)."),
               out: Path = typer.Option(..., "--out", help="Folder for the C library or the "
                                        "model file (created; quadsyn replaces only a folder "
                                        "it wrote)."),
               fmt: str | None = typer.Option(None, "--format", help="For a model.yaml: "
                                              "python-control | matlab | json (a model those "
                                              "tools load; not for controllers).")):
    """Write a controller's step as a self-contained C library (header, sources, Makefile,
    harness), or a model.yaml as a python-control, MATLAB or JSON model (--format)."""
    def stage():
        from .export.model_formats import export_model, looks_like_model
        if fmt is not None or looks_like_model(controller):
            if fmt is None:
                raise QuadsynError(f"{controller}: is a model file: --format python-control, "
                                   "matlab or json says what to write")
            with _writer(Path(out).parent):
                target = export_model(controller, fmt, out)
            print(f"export: wrote {target}")
            return
        from .export import export_controller
        with _writer(Path(out).parent):
            target, info = export_controller(controller, out)
        print(f"export: wrote {target} ({info['prefix']}.h; make builds lib{info['prefix']}.a "
              "and harness)")
    _guard(stage)


def _add_json() -> None:
    """--json on every command defined above (quadsyn.cli_json)."""
    from .cli_json import add_json_option
    add_json_option(app)


_add_json()

SIGPIPE_EXIT = 128 + 13     # as a shell reports a tool ended by SIGPIPE (`yes | head -1`)


def _standard_streams() -> None:
    """Point a closed stdin, stdout or stderr (``2>&-``) at os.devnull before anything opens a
    file: the next file opened would otherwise take descriptor 2 and receive what is written to
    stderr (Python then also sets ``sys.stderr`` to None, and ``print(file=None)`` writes to
    stdout)."""
    for fd, name in ((0, "stdin"), (1, "stdout"), (2, "stderr")):
        try:
            os.fstat(fd)
        except OSError:
            null = os.open(os.devnull, os.O_RDWR)      # the lowest free descriptor: fd itself
            if null != fd:
                os.dup2(null, fd)
                os.close(null)
        if getattr(sys, name) is None:
            setattr(sys, name, open(os.devnull, "r" if fd == 0 else "w", encoding="utf-8"))


BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _one_blas_thread() -> None:
    """numpy's BLAS on one thread for this process and the workers it starts, unless the user
    set it: quadsyn's matrices are small (tens of rows), where threads only add their
    synchronization, and on a busy machine they wait on each other (a law-recovery fit measured
    3x slower beside two busy processes). Set before numpy is first imported."""
    for var in BLAS_THREADS:
        os.environ.setdefault(var, "1")


def main():
    """The ``quadsyn`` command. A closed stdout or stderr (``quadsyn run r.yaml | head -1``, a
    reader gone, ``2>&-``) never stops the work or loses an artifact: what is written to it is
    dropped, every stage finishes. The exit code is the stage's; when it is 0 but stdout was
    closed before quadsyn wrote all of its lines it is 141 (128 + SIGPIPE, as for any Unix tool
    whose reader went away) and every artifact is written; 2 when stdout could not be written
    for another reason (a full disk), said on stderr."""
    _standard_streams()
    _one_blas_thread()
    from .progress import SafeStream
    out = sys.stdout = SafeStream(sys.stdout, 1)
    sys.stderr = SafeStream(sys.stderr, 2)
    try:
        app()
        code = 0
    except SystemExit as exc:
        code = exc.code
    out.flush()
    if code in (0, None) and out.broken:
        if isinstance(out.error, BrokenPipeError):
            code = SIGPIPE_EXIT
        else:                       # e.g. stdout redirected to a full disk
            print(f"error: stdout: cannot write ({out.error.strerror}): the result lines are "
                  "lost; the command finished and wrote its artifacts", file=sys.stderr)
            code = 2
    sys.stderr.flush()
    sys.exit(code)


if __name__ == "__main__":
    main()
