"""``quadsyn run``: identify (if the recipe has it), synthesize and validate, through artifacts.

A manifest (``<out>/manifest.json``, ``{"quadsyn_run": 1, "stages": {...}}``) records, per
stage, a hash of everything the stage read (its recipe section, the vehicle block, the files it
used, quadsyn's version) and the sha256 of every file it wrote. A stage whose inputs hash the
same and whose outputs are still as written is skipped; ``--force`` runs every stage. The
``quadsyn_run`` marker (the format version) is what makes a folder a quadsyn run folder: a
``manifest.json`` without it is a user's file, and the folder is refused
(:func:`quadsyn.artifacts.run_manifest`). The whole run holds the run folder's writer lock.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import warnings
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..artifacts import (
    MANIFEST_TMP,
    RUN_FORMAT,
    RUN_MARKER,
    artifact_path,
    check_output,
    plain,
    run_manifest,
    sha256,
    writer_lock,
)
from ..errors import OutputError, RecipeError
from ..recipe import Recipe
from ..sim.sweep import CONNECT_TIMEOUT_S, DrawPool
from ..spec import Spec, format_version, named_files, nested, option, optional, required, short
from .identify import run_identify
from .synthesize import run_synthesize
from .validate import run_validate


def _digest(*parts) -> str:
    blob = json.dumps(plain(list(parts)), sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def _outputs(folder: Path) -> dict:
    return {str(p.relative_to(folder)): sha256(p) for p in sorted(folder.rglob("*"))
            if p.is_file()}


def _content(path: Path) -> str | None:
    """sha256 of a file; of a folder (a ROS 2 bag), of its files' names and sha256; None when
    missing."""
    path = Path(path)
    if path.is_file():
        return sha256(path)
    if path.is_dir():
        listing = [[str(p.relative_to(path)), sha256(p)] for p in sorted(path.rglob("*"))
                   if p.is_file()]
        return hashlib.sha256(json.dumps(listing).encode()).hexdigest()
    return None


def _files(paths, root: Path) -> list:
    """[path, content sha256] of each input file (or folder), the path relative to the run
    folder ``root`` (the rule of :func:`quadsyn.artifacts.artifact_path`), so the digest is the
    same for two run folders side by side and for a run folder moved as a whole."""
    return [[artifact_path(p, root), _content(p)] for p in paths]


def stage_files(section, *extra) -> list:
    """Every file a stage reads: those its parsed recipe ``section`` names (each ``Path`` in
    its specs, :func:`quadsyn.spec.named_files`: logs, validation logs, plant models, reference
    CSVs and logs, flown_law logs, and whatever a new spec resolves) and the ``extra`` ones
    (the model file)."""
    out = []
    for p in (*named_files(section), *(e for e in extra if e is not None)):
        if p not in out:
            out.append(p)
    return out


def _hex64(v, k):
    if not (isinstance(v, str) and len(v) == 64 and all(c in "0123456789abcdef" for c in v)):
        raise RecipeError(f"{k} should be a sha256 (64 hex digits) but is {short(v)}")
    return v


def _outputs_map(v, k):
    if not isinstance(v, dict):
        raise RecipeError(f"{k} should be a mapping of file -> sha256 but is "
                          f"{type(v).__name__}")
    for name, digest in v.items():
        _hex64(digest, f"{k}.{name}")
    return v


@dataclass(frozen=True)
class ManifestEntry(Spec):
    """One stage's record: the digest of what it read, the sha256 of every file it wrote."""

    inputs: str = required(_hex64, doc="sha256 of the stage's inputs")
    outputs: dict = required(_outputs_map, doc="file (relative to the stage folder) -> sha256")


@dataclass(frozen=True)
class ManifestStages(Spec):
    """``manifest.json``'s ``stages``: one entry per stage that ran."""

    identify: ManifestEntry | None = option(optional(nested(ManifestEntry)), None,
                                            doc="identify's record")
    synthesize: ManifestEntry | None = option(optional(nested(ManifestEntry)), None,
                                              doc="synthesize's record")
    validate: ManifestEntry | None = option(optional(nested(ManifestEntry)), None,
                                            doc="validate's record")


STAGE_NAMES = ManifestStages.keys()           # the stages of a run, in order


@dataclass(frozen=True)
class ManifestFile(Spec):
    """``manifest.json``: the run-folder marker and format, and the stages' records."""

    quadsyn_run: int = required(format_version(RUN_FORMAT, "run folders", "run"),
                                doc="the marker of a quadsyn run folder: its format version")
    stages: ManifestStages = required(nested(ManifestStages), doc="one record per stage")


class Manifest:
    """The run folder's record of what each stage read and wrote.

    Only a manifest quadsyn wrote is read (:func:`quadsyn.artifacts.run_manifest`: the
    ``quadsyn_run`` marker, or the earlier unmarked layout where it is recognisable); any other
    ``manifest.json`` raises :class:`OutputError` and is never rewritten. A marked manifest
    whose records do not parse (edited by hand) records nothing: every stage runs again, and a
    warning names the file and the key (none when ``quiet``: ``--force`` reruns them anyway).
    """

    def __init__(self, path: Path, quiet: bool = False):
        self.path = Path(path)
        doc = run_manifest(self.path.parent)
        self.data = {}
        if doc is not None:
            try:
                ManifestFile.parse(doc, f"{self.path}:")
                self.data = dict(doc["stages"])
            except RecipeError as exc:
                if not quiet:
                    warnings.warn(f"{exc}; every stage runs again", stacklevel=2)

    def up_to_date(self, stage: str, inputs: str, folder: Path) -> bool:
        entry = self.data.get(stage)
        return bool(entry and entry.get("inputs") == inputs and folder.is_dir()
                    and entry.get("outputs") == _outputs(folder))

    def record(self, stage: str, inputs: str, folder: Path) -> None:
        self.data[stage] = {"inputs": inputs, "outputs": _outputs(folder)}
        self.write()

    def write(self) -> None:
        """Replace the manifest file atomically (a killed write leaves the old one), through a
        temporary file of a name only this call holds."""
        doc = {RUN_MARKER: RUN_FORMAT, "stages": self.data}
        fd, tmp = tempfile.mkstemp(prefix=MANIFEST_TMP, dir=self.path.parent)
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(json.dumps(doc, indent=2))
            os.replace(tmp, self.path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)         # made by this call: ours
            raise


def run_all(recipe: Recipe, out: Path | None = None, force: bool = False,
            runs: int | None = None, backend: str = "local", scheduler: str | None = None, *,
            connect_timeout: float = CONNECT_TIMEOUT_S, allow_failed_draws: int = 0):
    """Run the stages in order; yield one line per stage (``runs``, ``backend``,
    ``scheduler``, ``connect_timeout`` and ``allow_failed_draws`` as for
    :func:`run_validate`). A sweep's cluster is connected before the first stage."""
    root = check_output(Path(out) if out is not None else Path("runs") / recipe.name, root=True)
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{root}: cannot create the run folder ({exc.strerror})") from None
    sweeps = recipe.validate is not None and (runs or recipe.validate.sweep is not None)
    pool = DrawPool(backend, scheduler=scheduler, connect_timeout=connect_timeout) \
        if sweeps and scheduler is not None else None
    with writer_lock(root), (pool if pool is not None else nullcontext()):
        yield from _run_locked(recipe, check_output(root, root=True), force, runs,
                               {"backend": backend, "scheduler": scheduler, "pool": pool,
                                "connect_timeout": connect_timeout,
                                "allow_failed_draws": allow_failed_draws})


def _run_locked(recipe: Recipe, root: Path, force: bool, runs, sweep: dict):
    manifest = Manifest(root / "manifest.json", quiet=force)   # --force: runs every stage anyway
    try:
        if not manifest.path.is_file():
            manifest.write()        # the folder is recognisably quadsyn's before any stage runs
    except OSError as exc:
        raise OutputError(f"{root}: cannot write the manifest ({exc.strerror})") from None
    raw = recipe.raw
    common = (__version__, raw.get("vehicle"))
    model = recipe.model
    stages = []
    if recipe.identify is not None and recipe.model is None:
        stages.append(("identify", root / "identify",
                       lambda: run_identify(recipe, None, root / "identify"),
                       lambda: _digest(common, raw.get("identify"),
                                       _files(stage_files(recipe.identify), root))))
        model = root / "identify" / "model.yaml"
    if recipe.controllers:
        stages.append(("synthesize", root / "synthesize",
                       lambda: run_synthesize(recipe, model, root / "synthesize"),
                       lambda: _digest(common, raw.get("synthesize"),
                                       _files(stage_files(recipe.controllers, model), root))))
    if recipe.validate is not None:
        stages.append(("validate", root / "validate",
                       lambda: run_validate(recipe, root / "synthesize", root / "validate",
                                            runs, **sweep),
                       lambda: _digest(common, raw.get("validate"), raw.get("model"), runs,
                                       _files(stage_files(recipe.validate, model), root),
                                       _outputs(root / "synthesize")
                                       if (root / "synthesize").is_dir() else {})))
    for stage, folder, run, inputs in stages:
        key = inputs()
        if not force and manifest.up_to_date(stage, key, folder):
            yield f"{stage}: up to date ({stage_summary(stage, folder)})"
            continue
        target = run()
        manifest.record(stage, key, folder)
        yield f"{stage}: wrote {stage_summary(stage, target)}"


def stage_summary(stage: str, folder: Path) -> str:
    """What a stage's line names: its report file when it writes one, else its folder."""
    if stage in ("identify", "validate"):
        return str(Path(folder) / "report.html")
    names = sorted(p.stem for p in Path(folder).glob("*.yaml"))
    return f"{folder} ({', '.join(names)})" if names else str(folder)
