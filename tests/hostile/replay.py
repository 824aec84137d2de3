"""Replay hostile cases through the quadsyn command line and judge the outcome.

Shared by tests/hostile/test_corpus.py and benchmarks/hostile_table.py. A case runs in a copy of
its corpus folder (with ``_shared/`` beside it) in a scratch directory, either in-process through
the CLI's Typer app (fast; a SIGALRM timer turns a hang into :class:`Hang`) or as a
``python -m quadsyn.cli`` subprocess with a timeout. The verdict compares the exit code with the
expected one, checks the stderr line and that a refusal wrote nothing.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import subprocess
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from quadsyn.artifacts import sha256

CORPUS = Path(__file__).resolve().parent / "corpus"
MAX_LINE = 400          # a stderr line longer than this quotes too much (paths and key lists
MAX_WORD = 120          # included); no word (a path, a quoted value) longer than a line
USER_TEXT = "a user's file that quadsyn must never remove\n"


class Hang(BaseException):
    """Raised by the alarm in an in-process run (a BaseException: the CLI's guard, which maps
    every Exception to exit 1, must not swallow it)."""


def load_cases() -> list[dict]:
    return yaml.safe_load((CORPUS / "cases.yaml").read_text())


@dataclass
class Outcome:
    code: int | None            # None: it hung (timed out)
    stdout: str = ""
    stderr: str = ""
    changed: list[str] = field(default_factory=list)     # paths created, changed or removed
    lost: list[str] = field(default_factory=list)        # user files that did not survive


HASH_MAX_BYTES = 64 * 2 ** 20   # larger files (the sparse ones setup makes) by size and mtime


def snapshot(root: Path) -> dict[str, tuple]:
    """Every entry under ``root``: kind and, for regular files, size and content hash."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = p.lstat()
            rel = str(p.relative_to(root))
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                out[rel] = ("dir",)
            elif p.is_file() and st.st_size > HASH_MAX_BYTES:     # a sparse oversized log:
                out[rel] = ("file", st.st_size, st.st_mtime_ns)    # hashing it is the hang
            elif p.is_file():
                out[rel] = ("file", st.st_size, sha256(p))
            else:
                out[rel] = ("special", st.st_mode)
    return out


HOLD = ("import sys\nfrom quadsyn.artifacts import writer_lock\n"
        "with writer_lock(sys.argv[1]):\n    print('locked', flush=True)\n    sys.stdin.read()\n")
_HOLDERS: list[subprocess.Popen] = []     # writers started by setup ``lock``, ended by replay
_RUNS: dict[str, Path] = {}              # the run folder built once per process (setup ``runs``)


def _hold(folder: Path) -> None:
    """Start another process that holds quadsyn's writer lock of ``folder`` (a concurrent
    writer) until :func:`_release`."""
    folder.mkdir(parents=True, exist_ok=True)
    p = subprocess.Popen([sys.executable, "-c", HOLD, str(folder)], text=True,
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    _HOLDERS.append(p)
    assert p.stdout.readline().strip() == "locked"


def _release() -> None:
    while _HOLDERS:
        p = _HOLDERS.pop()
        p.stdin.close()
        p.wait(30)


def _run_folder() -> Path:
    """A validated run of the shared kinematic controller (validate/ only), built once."""
    if "run" not in _RUNS:
        import tempfile
        d = Path(tempfile.mkdtemp(prefix="quadsyn-corpus-run-"))
        shared = CORPUS / "_shared"
        (d / "r.yaml").write_text(
            f"name: c\nmodel: {shared / 'model.yaml'}\nsynthesize:\n  controllers:\n"
            "    - {name: kin, type: kinematic, K1: [1, 1, 1, 1], K2: [2, 2, 2, 10]}\n"
            "validate:\n  dt: 0.05\n  scenarios:\n    - name: s\n      duration_s: 1\n"
            "      reference: {type: lissajous, x: [1, 0.4, 0], y: [1, 0.8, 0], "
            "z: [0.5, 0.2, 1], psi: 0}\n"
            "      initial: {eta: [0, 0, 1, 0], mu: [0, 0, 0, 0]}\n"
            "      plant: model\n      controllers: [kin]\n")
        code, _, err = invoke(["validate", "r.yaml", "--controllers", str(shared / "ctrl"),
                               "--out", "run/validate"], d)
        assert code == 0, err
        _RUNS["run"] = d / "run"
    return _RUNS["run"]


def prepare(case: dict, scratch: Path) -> tuple[Path, list[Path]]:
    """Copy the case (and the shared files) into ``scratch``; make its setup. Returns the
    working directory and the user files that must survive (``setup``: ``user_file`` with the
    standard text, ``user_files`` {path: text}, ``fifo``, ``pad``, ``runs`` [names of run
    folders to copy in], ``lock`` [folders another writer holds while the case runs])."""
    base = scratch / "corpus"
    base.mkdir(parents=True, exist_ok=True)
    if not (base / "_shared").exists():
        shutil.copytree(CORPUS / "_shared", base / "_shared")
    cwd = base / case["id"]
    if (CORPUS / case["id"]).is_dir():
        shutil.copytree(CORPUS / case["id"], cwd)
    else:                                   # a case made entirely at test time (git keeps
        cwd.mkdir()                         # no empty folder)
    users = []
    setup = case.get("setup") or {}
    if "fifo" in setup:
        os.mkfifo(cwd / setup["fifo"])
    files = dict(setup.get("user_files") or {})
    if "user_file" in setup:
        files[setup["user_file"]] = USER_TEXT
    for name, text in files.items():
        p = cwd / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
        users.append((p, text))
    for name, size in (setup.get("sparse") or {}).items():   # a hole up to size: no disk used
        with open(cwd / name, "ab") as fh:
            fh.truncate(size)
    for name, size in (setup.get("pad") or {}).items():
        with open(cwd / name, "a") as fh:
            fh.write(("#" + "x" * 78 + "\n") * (size // 80 + 1))
    for name in setup.get("runs") or []:
        shutil.copytree(_run_folder(), cwd / name)
    for name in setup.get("lock") or []:
        _hold(cwd / name)
    return cwd, users


@contextlib.contextmanager
def _alarm(seconds: float):
    def fire(signum, frame):
        raise Hang()
    old = signal.signal(signal.SIGALRM, fire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def invoke(args: list[str], cwd: Path, timeout: float = 60.0,
           subprocess_run: bool = False) -> tuple[int | None, str, str]:
    """Run ``quadsyn -q <args>`` in ``cwd``: (exit code or None if it hung, stdout, stderr)."""
    if subprocess_run:
        try:
            p = subprocess.run([sys.executable, "-m", "quadsyn.cli", "-q", *args], cwd=cwd,
                               capture_output=True, text=True, timeout=timeout,
                               stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired as exc:
            return None, str(exc.stdout or ""), str(exc.stderr or "")
        return p.returncode, p.stdout, p.stderr
    from typer.testing import CliRunner

    from quadsyn.cli import app
    here = os.getcwd()
    saved = warnings.showwarning
    os.chdir(cwd)
    try:
        with warnings.catch_warnings(), _alarm(timeout):
            # the filters of a fresh interpreter (what a user's `quadsyn` process has), but each
            # warning shown every time rather than once per place in the code
            warnings.resetwarnings()
            warnings.simplefilter("always")
            for quiet in (DeprecationWarning, PendingDeprecationWarning, ImportWarning,
                          ResourceWarning):
                warnings.simplefilter("ignore", quiet)
            res = CliRunner().invoke(app, ["-q", *args], catch_exceptions=True)
    except Hang:
        return None, "", ""
    finally:
        os.chdir(here)
        warnings.showwarning = saved
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        # an exception that escaped the CLI's guard: the user would see a traceback
        return 1, res.stdout, res.stderr + f"\nTraceback: {type(res.exception).__name__}"
    return res.exit_code, res.stdout, res.stderr


def replay(case: dict, scratch: Path, timeout: float = 60.0,
           subprocess_run: bool = False) -> Outcome:
    try:
        cwd, users = prepare(case, scratch)
        before = snapshot(scratch)
        code, out, err = invoke(case["command"], cwd, timeout, subprocess_run)
        after = snapshot(scratch)
    finally:
        _release()
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    lost = [str(p.relative_to(scratch)) for p, text in users
            if not p.is_file() or p.read_text() != text]
    return Outcome(code, out, err, changed, lost)


def problems(case: dict, o: Outcome) -> list[str]:
    """What is wrong with outcome ``o`` of ``case`` (empty: as the manifest says)."""
    bad = []
    if o.code is None:
        return ["hang"]
    if o.code != case["exit"]:
        bad.append(f"exit {o.code}, expected {case['exit']}")
    if o.lost:
        bad.append(f"user file lost: {o.lost}")
    lines = o.stderr.strip().splitlines()
    if "Traceback" in o.stderr:
        bad.append("traceback on stderr")
    if o.code == 2:
        if len(lines) != 1:
            bad.append(f"{len(lines)} stderr lines instead of one")
        if lines and len(lines[-1]) > MAX_LINE:
            bad.append(f"stderr line of {len(lines[-1])} characters")
        if lines and max(map(len, lines[-1].split(" "))) > MAX_WORD:
            bad.append(f"a word of {max(map(len, lines[-1].split(' ')))} characters quoted")
        if o.changed:
            bad.append(f"wrote {o.changed[:3]}")
    if case.get("stderr") and not re.search(case["stderr"], o.stderr):
        bad.append(f"stderr does not match {case['stderr']!r}")
    return bad


def verdict(case: dict, o: Outcome) -> str:
    """One of exit 0, exit 2, exit 1, hang, silent acceptance (exit 0 where 2 was expected),
    other (another exit code)."""
    if o.code is None:
        return "hang"
    if o.code == 0 and case["exit"] == 2:
        return "silent acceptance"
    return {0: "exit 0", 1: "exit 1", 2: "exit 2"}.get(o.code, "other")
