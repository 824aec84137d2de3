"""Where a result comes from: recipe name and hash, quadsyn version and commit, model and logs.

:func:`provenance` is written into ``validate/metrics.json`` (so a page rebuilt from artifacts
shows it too) and shown at the top of every report. Everything in it is deterministic for a
given recipe, code and input files; the date is added by the page, never stored here.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

from . import __version__
from .artifacts import sha256
from .errors import QuadsynError
from .safe_yaml import load_yaml


def file_sha256(path) -> str | None:
    """:func:`quadsyn.artifacts.sha256` of the file, None when it cannot be read."""
    try:
        return sha256(path)
    except OSError:
        return None


def git_commit() -> str | None:
    """The commit of the quadsyn checkout (with ``+changes`` if its tracked files differ), or
    None when quadsyn is not run from a git checkout."""
    root = Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                              capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain",
                                "--untracked-files=no", "--", "quadsyn"],
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+changes" if dirty.stdout.strip() else "")


def _model_sources(path) -> list[dict]:
    """The model's ``sources`` (path, sha256), each path resolved against the model's folder."""
    from .artifacts import resolve_artifact_path
    try:
        doc = load_yaml(Path(path), QuadsynError)      # the hardened loader, as every reader
    except QuadsynError:
        return []
    src = doc.get("sources") if isinstance(doc, dict) else None
    return [{"path": str(resolve_artifact_path(s.get("path"), Path(path).parent)),
             "sha256": s.get("sha256")} for s in src or [] if isinstance(s, dict)]


def provenance(recipe, artifacts: dict, folder=None) -> dict:
    """Recipe (name, path, sha256), quadsyn (version, git commit), the model the controllers
    were built on (path, sha256; from their ``model_source``) and the logs it was identified
    from (from the model's ``sources``).

    ``artifacts`` are controllers as :func:`quadsyn.controllers.artifact.read_controller` reads them
    (``model_source.path`` resolved). With ``folder`` (where the provenance is written) every
    path is written relative to it (:func:`quadsyn.artifacts.artifact_path`).
    """
    from .artifacts import artifact_path

    def written(p) -> str:
        return str(p) if folder is None else artifact_path(p, folder)
    models = {}
    for art in artifacts.values():
        src = art.get("model_source") if isinstance(art, dict) else None
        if isinstance(src, dict) and src.get("path"):
            models[str(src["path"])] = src.get("sha256")
    logs = []
    for path in models:
        for s in _model_sources(path):
            s = {**s, "path": written(s["path"])}
            if s not in logs:
                logs.append(s)
    return {"recipe": recipe.name, "recipe_path": written(recipe.path),
            "recipe_sha256": file_sha256(recipe.path), "quadsyn": __version__,
            "git_commit": git_commit(), "dt": recipe.validate.dt if recipe.validate else None,
            "models": [{"path": written(p), "sha256": h} for p, h in models.items()],
            "logs": logs}
