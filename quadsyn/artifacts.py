"""Writing a stage's artifacts all at once: a failing stage leaves nothing half-written."""

from __future__ import annotations

import contextlib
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
STAGING = ".quadsyn-staging"       # in a staging folder while it is being written: the pid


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


MANIFEST_TMP = "manifest.tmp"      # a run folder's manifest while it is being replaced


def _left_by_quadsyn(root: Path) -> bool:
    """True if run folder ``root`` holds only what an interrupted ``quadsyn run`` leaves before
    its manifest is written: stage folders it stamped (nothing foreign in them), staging or
    replaced folders (``.<stage>.*`` carrying the staging mark or a stamp) and the manifest's
    temporary file."""
    for p in root.iterdir():
        if p.is_symlink():
            return False
        if p.is_file() and p.name == MANIFEST_TMP:
            continue
        if not p.is_dir():
            return False
        if p.name.startswith(".") and (p / STAGING).is_file():
            continue
        if _stamped_files(p) is None or _foreign(p):
            return False
    return True


def check_output(out: Path, *, root: bool = False) -> Path:
    """Refuse an output folder that is not quadsyn's own to write or replace.

    ``out`` may be missing, empty, or a folder quadsyn stamped that holds nothing but what it
    wrote. ``root=True`` is a run folder (``quadsyn run --out``), recognised by its
    ``manifest.json``; only its stage folders and manifest are replaced, never the folder.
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
            if (out / "manifest.json").is_file() or _left_by_quadsyn(out):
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
    """Remove staging and replaced folders of ``name`` left by an interrupted quadsyn."""
    removed = []
    for p in parent.glob(f".{name}.*"):
        if not p.is_dir() or p.is_symlink():
            continue
        try:
            pid = int((p / STAGING).read_text().strip())
        except (OSError, ValueError):
            pid = None
        stale = (pid is not None and not _alive(pid)) or \
            (p.name == f".{name}.old" and _stamped_files(p) is not None)
        if stale:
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

    ``out`` must pass :func:`check_output`. The staging folder carries the writer's pid until
    it has replaced ``out`` (so that one left by a run killed at any moment, even between the
    renames, is removed at the next start); the finished folder gets the user's umask and a
    stamp listing the files written, which is what lets a later run replace it.
    """
    out = check_output(Path(out))
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        remove_stale(out.parent, out.name)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    except OSError as exc:
        raise environment_fault(exc, f"create the folder for its files in {out.parent}", out
                                ) from None
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        (tmp / STAGING).write_text(str(os.getpid()))
        yield tmp
        files = [e for e in _entries(tmp) if e != STAGING]
        (tmp / STAMP).write_text(json.dumps({"tool": "quadsyn", "files": files}))
        check_output(out)                 # nothing foreign appeared while we worked
    except OSError as exc:                # the disk is full, the folder unwritable, ...
        left = _discard(tmp)
        raise environment_fault(exc, f"write {out}{left}",
                                exc.filename if exc.filename is not None else out) from None
    except BaseException:
        _discard(tmp)
        raise
    _install(tmp, out)
    try:
        (out / STAGING).unlink()          # a kill just before: check_output ignores the mark
    except OSError:
        pass


def _discard(tmp: Path) -> str:
    """Remove the staging folder ``tmp`` (read-only parts made writable first); '' when it is
    gone, else a phrase naming what is left for the user to remove."""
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
    """Put the finished folder ``tmp`` in the place of ``out``: the old ``out`` goes aside,
    ``tmp`` takes its name, the old one is removed. A rename the file system refuses
    (permissions, an immutable folder, a full disk) puts the old ``out`` back, removes ``tmp``
    and says why: nothing half-replaced, nothing left behind."""
    old = out.with_name(f".{out.name}.old")
    moved = False
    try:
        if out.exists():
            shutil.rmtree(old, ignore_errors=True)
            out.rename(old)
            moved = True
        tmp.rename(out)
    except OSError as exc:
        restored = ""
        if moved:
            try:
                old.rename(out)
            except OSError:
                restored = f" (the previous {out.name} is kept as {old})"
        left = _discard(tmp)
        raise environment_fault(exc, f"put the new {out.name} in place{restored}{left}",
                                out) from None
    if moved:
        _discard(old)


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
