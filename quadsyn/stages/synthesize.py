"""The synthesize stage: one certified artifact per controller of the recipe."""

from __future__ import annotations

from pathlib import Path

from .. import progress
from ..artifacts import artifact_path, check_output, sha256, staged_dir, write_yaml
from ..controllers import REGISTRY, SynthesisContext
from ..controllers.artifact import FORMAT, parse_artifact, seal
from ..controllers.base import UsedArtifacts
from ..errors import QuadsynError, RecipeError
from ..recipe import Recipe
from ..spec import digest
from .common import resolve_model, stage_dir


def entry_digests(recipe: Recipe, uses: dict[str, tuple]) -> dict[str, str]:
    """Digest of every ``synthesize.controllers`` entry, by name: its name, type and parsed
    spec (:func:`quadsyn.spec.digest`) and the digests of the earlier entries its synthesis
    read (``uses[name]``), so an artifact built on another goes stale with it."""
    out: dict[str, str] = {}
    for entry in recipe.controllers:
        used = {u: out.get(u) for u in uses.get(entry.name, ())}
        out[entry.name] = digest({"name": entry.name, "type": entry.type, "spec": entry.spec,
                                  "uses": used})
    return out


def synthesize_all(recipe: Recipe, model_path: Path | None = None,
                   out: Path | None = None) -> dict[str, dict]:
    """Artifacts of every controller, in recipe order (later ones may use earlier ones).

    A controller built on a velocity model records it as ``model_source: {path, sha256}``, the
    path relative to the synthesize folder (``out``, else runs/<recipe>/synthesize) by the rule
    of :func:`quadsyn.artifacts.artifact_path`; readers resolve it against the folder the
    controller YAML is read from (:func:`quadsyn.controllers.artifact.read_controller`).
    """
    folder = stage_dir(recipe, "synthesize", out)
    if not recipe.controllers:
        raise RecipeError(f"{recipe.path}: has no synthesize.controllers")
    needs_model = any(REGISTRY[c.type].needs_model for c in recipe.controllers)
    model, source = resolve_model(recipe, model_path, out) if needs_model else (None, None)
    if model is not None and model.is_second_order:
        entry = next(c for c in recipe.controllers if REGISTRY[c.type].needs_model)
        raise RecipeError(f"{recipe.path}: {entry.key} ({entry.type}) is built on the paper's "
                          f"first-order model but {source} is second_order; set model: to the "
                          "first_order.yaml identify wrote beside it (its stated first-order "
                          "reduction) or use identify.structure: diagonal")
    artifacts: dict[str, dict] = {}
    uses: dict[str, tuple] = {}
    with progress.task("synthesize", len(recipe.controllers)) as step:
        for entry in recipe.controllers:
            family = REGISTRY[entry.type]
            earlier = UsedArtifacts(artifacts)
            context = SynthesisContext(entry.key, model, earlier, folder)
            step(f"{entry.name} ({entry.type})")
            try:
                artifact = family.synthesize(entry.spec, context)
            except QuadsynError as exc:
                raise type(exc)(f"{recipe.path}: {exc}") from None
            step(f"{entry.name} ({entry.type})", done=True)
            if family.needs_model and source is not None:
                artifact["model_source"] = {"path": artifact_path(source, folder),
                                            "sha256": sha256(source)}
            uses[entry.name] = tuple(sorted(earlier.used))
            artifact["recipe_entry"] = {"sha256": entry_digests(recipe, uses)[entry.name]}
            if uses[entry.name]:
                artifact["recipe_entry"]["uses"] = list(uses[entry.name])
            artifact["format"] = FORMAT
            seal(artifact)                # last: the seal covers every key set above
            try:                          # the family's artifact spec holds what it wrote
                parse_artifact(family, artifact, f"{entry.name}.yaml")
            except QuadsynError as exc:
                raise TypeError(f"controller family {entry.type!r} wrote an artifact its own "
                                f"artifact spec refuses: {exc}") from None
            artifacts[entry.name] = artifact
    return artifacts


def run_synthesize(recipe: Recipe, model_path: Path | None = None,
                   out: Path | None = None) -> Path:
    """Write ``<out>/<controller>.yaml`` for every controller."""
    target = check_output(stage_dir(recipe, "synthesize", out))   # refused before any work
    artifacts = synthesize_all(recipe, model_path, out)
    with staged_dir(target) as tmp:
        for name, art in artifacts.items():
            write_yaml(tmp / f"{name}.yaml", art)
    return target
