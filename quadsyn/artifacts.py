"""Writing a stage's artifacts all at once: a failing stage leaves nothing half-written."""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import yaml

from .errors import ModelError, OutputError, environment_fault
from .safe_yaml import load_yaml


def sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def plain(obj):
    """numpy scalars/arrays -> plain Python, recursively (YAML and JSON safe); NaN -> None."""
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return None if not np.isfinite(obj) else float(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def artifact_path(path, folder) -> str:
    """``path`` as it is written into an artifact that lives in ``folder``.

    The rule for every path inside an artifact (``sources[].path`` of model.yaml,
    ``model_source.path`` of a controller, the ``provenance`` of metrics.json, the report
    pages' headers, the file lists hashed into manifest.json): it is relative to the folder
    that holds the artifact file -- the stage folder for a stage's files, the run folder for
    ``manifest.json`` -- with ``/`` separators. Inputs outside that folder (logs, recipes,
    models) are relative too (``../../recipes/r.yaml``), so two runs of one recipe into sibling
    ``--out`` folders write the same bytes, and a run folder moved as a whole (identify beside
    synthesize) still finds its own files. Both paths are resolved first (symlinks followed):
    the operating system follows a symlinked folder before it applies ``..``, so the relative
    path must start from the real folder. A path that has no relative form (another drive) stays
    absolute. Read paths back with :func:`resolve_artifact_path`.
    """
    target = os.path.realpath(Path(path))
    try:
        rel = os.path.relpath(target, os.path.realpath(Path(folder)))
    except ValueError:                      # Windows: another drive
        return Path(target).as_posix()
    return Path(rel).as_posix()


def resolve_artifact_path(value, folder) -> Path:
    """The file a path written by :func:`artifact_path` names, for an artifact read from
    ``folder``; an absolute path (artifacts written before paths were relative) is kept."""
    path = Path(str(value))
    return path if path.is_absolute() else Path(folder) / path


STAMP = ".quadsyn-stage"          # in every folder quadsyn wrote: the files it wrote there
STAGING = ".quadsyn-staging"       # in a folder quadsyn made beside an output: its mark


def _stamped_files(folder: Path) -> set[str] | None:
    """The files quadsyn recorded writing in ``folder``, or None if it carries no stamp."""
    try:
        doc = json.loads((folder / STAMP).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(doc, dict) or doc.get("tool") != "quadsyn":
        return None
    return set(doc.get("files", []))


def _entries(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if not p.is_dir())


def _foreign(folder: Path) -> list[str]:
    """The files in ``folder`` quadsyn did not record writing (all of them without a stamp)."""
    mine = _stamped_files(folder)
    return [e for e in _entries(folder)
            if e not in (STAMP, STAGING) and (mine is None or e not in mine)]


# -- folders quadsyn makes beside an output (staging, the replaced folder) -------------------
#
# Each is made by ``tempfile.mkdtemp`` (a name nobody else holds, created exclusively) and at
# once given a mark: ``{"tool": "quadsyn", "pid": <the writer>, "nonce": <the folder's own
# random name>}``. quadsyn deletes such a folder only when the mark is there, names the folder
# it is in (a copied or renamed folder is not proof) and its writer is gone -- never a folder
# it merely expects by name (``.synthesize.old`` of a user stays).

def mark_made(folder: Path) -> Path:
    """Give ``folder``, just made by this process with a random name, quadsyn's mark."""
    (folder / STAGING).write_text(json.dumps({"tool": "quadsyn", "pid": os.getpid(),
                                              "nonce": folder.name}))
    return folder


def _make_marked(parent: Path, prefix: str) -> Path:
    return mark_made(Path(tempfile.mkdtemp(prefix=prefix, dir=parent)))


def made_mark(folder: Path) -> dict | None:
    """The mark of a folder quadsyn made (see above), or None."""
    try:
        doc = json.loads((folder / STAGING).read_text())
    except (OSError, ValueError):
        return None
    if (isinstance(doc, dict) and doc.get("tool") == "quadsyn" and type(doc.get("pid")) is int
            and doc.get("nonce") == folder.name):
        return doc
    return None


# -- run folders: quadsyn's only when their manifest.json says so ------------------------------

MANIFEST = "manifest.json"
RUN_MARKER = "quadsyn_run"         # manifest.json: {"quadsyn_run": RUN_FORMAT, "stages": {...}}
RUN_FORMAT = 1
STAGE_NAMES = ("identify", "synthesize", "validate")
MANIFEST_TMP = ".manifest.json."   # prefix of a manifest being written (mkstemp, then renamed)


def _is_sha(v) -> bool:
    return isinstance(v, str) and len(v) == 64 and all(c in "0123456789abcdef" for c in v)


def _legacy_manifest(root: Path, doc) -> bool:
    """True for the layout quadsyn wrote before the marker (``{"identify": {"inputs": sha,
    "outputs": {file: sha}}, ...}``), recognised only when it is exactly that, names at least
    one stage, and every stage it names is a folder quadsyn stamped. ``{}`` (what an earlier
    quadsyn wrote before its first stage) is any JSON and proves nothing."""
    if not isinstance(doc, dict) or not doc or not set(doc) <= set(STAGE_NAMES):
        return False
    for stage, entry in doc.items():
        if not (isinstance(entry, dict) and set(entry) == {"inputs", "outputs"}
                and _is_sha(entry["inputs"]) and isinstance(entry["outputs"], dict)
                and all(_is_sha(v) for v in entry["outputs"].values())):
            return False
        folder = root / stage
        if folder.is_symlink() or not folder.is_dir() or _stamped_files(folder) is None:
            return False
    return True


def run_manifest(root: Path) -> dict | None:
    """What ``root/manifest.json`` shows about the run folder ``root``: None when there is no
    manifest; the parsed document when it is quadsyn's (it carries ``quadsyn_run``, or is the
    earlier layout recognised by :func:`_legacy_manifest`); otherwise :class:`OutputError`
    naming the file and what to do. A manifest is never believed for less: a file named
    manifest.json with any text or any JSON in it does not make a folder quadsyn's."""
    path = Path(root) / MANIFEST
    if not path.exists() and not path.is_symlink():
        return None
    how = ("quadsyn takes over only a run folder whose manifest it wrote: choose another --out "
           "(or, if an earlier quadsyn wrote this folder, delete manifest.json and run again)")
    if path.is_symlink() or not path.is_file():
        raise OutputError(f"{path}: is not a regular file, so not quadsyn's run manifest; {how}")
    try:
        doc = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        raise OutputError(f"{path}: is not a quadsyn run manifest (not JSON); {how}") from None
    if isinstance(doc, dict) and RUN_MARKER in doc:
        version = doc[RUN_MARKER]
        if type(version) is not int or version < 1:
            raise OutputError(f"{path}: {RUN_MARKER} should be a format version (an integer "
                              f"from 1) but is {json.dumps(version)[:40]}; {how}")
        if version > RUN_FORMAT:
            raise OutputError(f"{path}: {RUN_MARKER} is {version} but this quadsyn writes run "
                              f"folders of format {RUN_FORMAT}; run the quadsyn that wrote it, "
                              "or choose another --out")
        return doc
    if _legacy_manifest(Path(root), doc):
        return {RUN_MARKER: RUN_FORMAT, "stages": doc}
    raise OutputError(f"{path}: is not a quadsyn run manifest (no '{RUN_MARKER}' key); {how}")


def _left_by_quadsyn(root: Path) -> bool:
    """True if run folder ``root`` (no manifest) holds only what an interrupted ``quadsyn run``
    of an earlier version left before its first manifest: stage folders it stamped (nothing
    foreign in them) and folders it made beside them (carrying their mark)."""
    for p in root.iterdir():
        if p.is_symlink() or not p.is_dir():
            return False
        if p.name.startswith(".") and made_mark(p) is not None:
            continue
        if _stamped_files(p) is None or _foreign(p):
            return False
    return True


def check_output(out: Path, *, root: bool = False) -> Path:
    """Refuse an output folder that is not quadsyn's own to write or replace.

    ``out`` may be missing, empty, or a folder quadsyn stamped that holds nothing but what it
    wrote. ``root=True`` is a run folder (``quadsyn run --out``), recognised by the marker in
    its ``manifest.json`` (:func:`run_manifest`); only its stage folders and manifest are
    replaced, never the folder.
    """
    out = Path(out)
    try:
        if out.is_symlink() or (out.exists() and not out.is_dir()):
            raise OutputError(f"{out}: exists and is not a folder; quadsyn writes its artifacts "
                              "into a folder of its own (choose another --out)")
        for parent in out.parents:
            if parent.exists() and not parent.is_dir():
                raise OutputError(f"{out}: {parent} is not a folder")
        if not out.is_dir():
            return out
        entries = _entries(out)
        if not entries:
            return out
        if root:
            if run_manifest(out) is not None or _left_by_quadsyn(out):
                return out
            raise OutputError(f"{out}: holds files quadsyn did not write (e.g. '{entries[0]}') "
                              "and no manifest.json; choose another --out")
        foreign = _foreign(out)
        if foreign:
            raise OutputError(f"{out}: holds files quadsyn did not write (e.g. '{foreign[0]}'); "
                              "quadsyn never replaces them: move them or choose another --out")
    except OSError as exc:
        raise OutputError(f"{out}: cannot use as output folder ({exc.strerror})") from None
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale(parent: Path, name: str) -> list[Path]:
    """Remove the folders an interrupted quadsyn made beside ``parent/name`` (staging, or the
    replaced folder): only those carrying their own mark (:func:`made_mark`) whose writer is gone,
    with nothing a user added to the replaced folder inside."""
    removed = []
    for p in parent.glob(f".{name}.*"):
        if not p.is_dir() or p.is_symlink():
            continue
        mark = made_mark(p)
        if mark is None or _alive(mark["pid"]):
            continue
        old = p / name                     # a replaced folder (killed between the renames)
        if old.is_dir() and not old.is_symlink() and _foreign(old):
            continue
        shutil.rmtree(p, ignore_errors=True)
        removed.append(p)
    return removed


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def staged_dir(out: Path):
    """Yield a temporary folder beside ``out``; on success it replaces ``out`` whole.

    ``out`` must pass :func:`check_output`; the folder it is written into is locked for the
    whole write (:func:`writer_lock`). The staging folder carries its mark (pid and its own
    random name) until it has replaced ``out``; the folder it replaces is first moved into a
    second marked folder of this writer, which alone is then deleted (a run killed at any moment,
    even between the renames, leaves only marked folders, removed at the next start); the
    finished folder gets the user's umask and a stamp listing the files written, which is what
    lets a later run replace it.
    """
    out = check_output(Path(out))
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise environment_fault(exc, f"create the folder for its files in {out.parent}", out
                                ) from None
    with writer_lock(out.parent):
        try:
            remove_stale(out.parent, out.name)
            tmp = _make_marked(out.parent, f".{out.name}.")
            os.chmod(tmp, 0o777 & ~_umask())
        except OSError as exc:
            raise environment_fault(exc, f"create the folder for its files in {out.parent}",
                                    out) from None
        try:
            yield tmp
            files = [e for e in _entries(tmp) if e != STAGING]
            (tmp / STAMP).write_text(json.dumps({"tool": "quadsyn", "files": files}))
            check_output(out)                 # nothing foreign appeared while we worked
        except OSError as exc:                # the disk is full, the folder unwritable, ...
            left = _discard(tmp)              # made by this call: ours
            raise environment_fault(exc, f"write {out}{left}",
                                    exc.filename if exc.filename is not None else out) from None
        except BaseException:
            _discard(tmp)
            raise
        _install(tmp, out)
        with contextlib.suppress(OSError):
            (out / STAGING).unlink()     # our mark; a kill just before: check_output ignores it


def _discard(tmp: Path) -> str:
    """Remove ``tmp``, a folder this writer made and marked (read-only parts made writable
    first); '' when it is gone, else a phrase naming what is left for the user to remove."""
    shutil.rmtree(tmp, ignore_errors=True)
    if os.path.lexists(tmp):                     # a part made read-only: make it writable
        for root, dirs, _files in os.walk(tmp):
            for d in (root, *(os.path.join(root, d) for d in dirs)):
                with contextlib.suppress(OSError):
                    os.chmod(d, 0o700)
        shutil.rmtree(tmp, ignore_errors=True)
    if os.path.lexists(tmp):
        return f" (and {tmp}, the unfinished folder, could not be removed: remove it by hand)"
    return ""


def _install(tmp: Path, out: Path) -> None:
    """Put the finished folder ``tmp`` in the place of ``out``: the old ``out`` is moved into a
    second marked folder of this writer (never a name a user's folder could have), ``tmp``
    takes its name, and only that marked folder is removed. A rename the file system refuses
    (permissions, an immutable folder, a full disk) puts the old ``out`` back, removes ``tmp``
    and says why: nothing half-replaced, nothing left behind."""
    trash = None
    try:
        if out.exists():
            trash = _make_marked(out.parent, f".{out.name}.")
            out.rename(trash / out.name)
        tmp.rename(out)
    except OSError as exc:
        restored = ""
        if trash is not None and (trash / out.name).exists():
            try:
                (trash / out.name).rename(out)
            except OSError:
                restored = f" (the previous {out.name} is kept in {trash})"
        left = _discard(tmp)
        if trash is not None and not restored:
            _discard(trash)
        raise environment_fault(exc, f"put the new {out.name} in place{restored}{left}",
                                out) from None
    if trash is not None:
        _discard(trash)                    # made by this call: ours


# -- one writer per folder ---------------------------------------------------------------------
#
# A writer holds an exclusive flock(2) on the folder it writes into -- the run folder for
# ``run``, the folder that holds the stage folder for a stage command, ``export`` and
# ``report`` -- through a descriptor of the folder itself: no lock file is written, so nothing is
# left in a user's folder and no file of theirs can be taken for one. The kernel drops the lock
# when the process ends, however it ends. A second writer is refused at once naming the
# holder's pid (from /proc/locks). Locks are re-entrant within a process (``run`` holds its run
# folder while its stages lock it again).

_HELD: dict[tuple[int, int], list] = {}      # (st_dev, st_ino) -> [fd, depth, pid]


def _holder(st: os.stat_result) -> int | None:
    """The pid holding a flock on the file of ``st``, from /proc/locks (Linux), or None."""
    want = (os.major(st.st_dev), os.minor(st.st_dev), st.st_ino)
    try:
        lines = Path("/proc/locks").read_text().splitlines()
    except OSError:
        return None
    for line in lines:
        parts = line.split()
        if len(parts) < 6 or parts[1] == "->" or parts[1] != "FLOCK":
            continue
        try:
            major, minor, ino = parts[5].split(":")
            if (int(major, 16), int(minor, 16), int(ino)) == want:
                return int(parts[4])
        except ValueError:
            continue
    return None


@contextlib.contextmanager
def writer_lock(folder: Path):
    """Hold the one-writer lock of ``folder`` (or of its nearest existing parent, when it is not
    made yet) for the block; :class:`OutputError` at once when another process holds it.
    A file system without flock on folders writes unlocked."""
    folder = Path(folder)
    where = next((p for p in (folder, *folder.parents) if p.is_dir()), None)
    if where is None:
        yield
        return
    try:
        fd = os.open(where, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        yield                               # a folder we cannot open; the write will say why
        return
    locked = kept = False
    try:
        st = os.fstat(fd)
        key = (st.st_dev, st.st_ino)
        held = _HELD.get(key)
        if held is not None and held[2] == os.getpid():
            held[1] += 1
            locked = True
        else:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                pid = _holder(st)
                who = f"quadsyn (pid {pid})" if pid else "another quadsyn process"
                raise OutputError(f"{where}: is being written by {who}; wait for it or choose "
                                  "another --out") from None
            except OSError:
                pass                        # no flock here (some network file systems)
            else:
                _HELD[key] = [fd, 1, os.getpid()]
                locked = kept = True
    finally:
        if not kept:
            os.close(fd)                    # the lock is held by the descriptor in _HELD
    try:
        yield
    finally:
        if locked:
            held = _HELD[key]
            held[1] -= 1
            if held[1] == 0:
                del _HELD[key]
                os.close(held[0])           # releases the lock


def write_yaml(path: Path, data) -> None:
    Path(path).write_text(yaml.safe_dump(plain(data), sort_keys=False, width=100))


def write_json(path: Path, data) -> None:
    Path(path).write_text(json.dumps(plain(data), indent=2))


def read_yaml(path, error=ModelError) -> dict:
    path = Path(path)
    data = load_yaml(path, error)
    if not isinstance(data, dict):
        raise error(f"{path}: should hold a mapping")
    return data
