"""The synthesize stage: one certified artifact per controller of the recipe."""

from __future__ import annotations

from pathlib import Path

from ..artifacts import sha256, staged_dir, write_yaml
from ..controllers import REGISTRY, SynthesisContext
from ..errors import QuadsynError, RecipeError
from ..recipe import Recipe
from .common import resolve_model, stage_dir


def synthesize_all(recipe: Recipe, model_path: Path | None = None,
                   out: Path | None = None) -> dict[str, dict]:
    """Artifacts of every controller, in recipe order (later ones may use earlier ones)."""
    if not recipe.controllers:
        raise RecipeError(f"{recipe.path}: has no synthesize.controllers")
    needs_model = any(REGISTRY[c["type"]].needs_model for c in recipe.controllers)
    model, source = resolve_model(recipe, model_path, out) if needs_model else (None, None)
    context = SynthesisContext(model=model, artifacts={},
                               vehicle={"dx": recipe.dx, "dy": recipe.dy})
    for i, spec in enumerate(recipe.controllers):
        key = f"synthesize.controllers[{i}]"
        ctype = REGISTRY[spec["type"]]
        try:
            artifact = ctype.synthesize(spec, key, context)
        except QuadsynError as exc:
            raise type(exc)(f"{recipe.path}: {exc}") from None
        if ctype.needs_model and source is not None:
            artifact["model_source"] = {"path": str(source), "sha256": sha256(source)}
        context.artifacts[spec["name"]] = artifact
    return context.artifacts


def run_synthesize(recipe: Recipe, model_path: Path | None = None,
                   out: Path | None = None) -> Path:
    """Write ``<out>/<controller>.yaml`` for every controller."""
    artifacts = synthesize_all(recipe, model_path, out)
    target = stage_dir(recipe, "synthesize", out)
    with staged_dir(target) as tmp:
        for name, art in artifacts.items():
            write_yaml(tmp / f"{name}.yaml", art)
    return target
