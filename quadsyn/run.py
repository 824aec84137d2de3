"""``quadsyn run``: identify (if the recipe has it), synthesize and validate, through artifacts."""

from __future__ import annotations

from pathlib import Path

from .pipeline import run_identify
from .recipe import Recipe
from .synthesize import run_synthesize
from .validate import run_validate


def run_all(recipe: Recipe, out: Path | None = None, force: bool = False):
    """Run the stages in order; yield one line per stage."""
    root = Path(out) if out is not None else Path("runs") / recipe.name
    model = None
    if recipe.identify is not None and recipe.model is None:
        target = run_identify(recipe, None, root / "identify")
        model = target / "model.yaml"
        yield f"identify: wrote {target}"
    if recipe.controllers:
        target = run_synthesize(recipe, model, root / "synthesize")
        yield f"synthesize: wrote {target}"
    if recipe.validate is not None:
        target = run_validate(recipe, root / "synthesize", root / "validate")
        yield f"validate: wrote {target}"
