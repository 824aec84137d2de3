"""What every stage shares: where its folder is, and how a velocity model is loaded."""

from __future__ import annotations

from pathlib import Path

from ..models.model_file import read_model_file
from ..models.velocity import VelocityModel
from ..recipe import Recipe


def stage_dir(recipe: Recipe, stage: str, out: Path | None) -> Path:
    """The stage's folder: ``out`` or runs/<recipe>/<stage>."""
    return Path(out) if out is not None else Path("runs") / recipe.name / stage


def load_model(path: Path) -> VelocityModel:
    """A velocity model from a ``model.yaml``, checked."""
    model = VelocityModel.from_dict(read_model_file(path), str(path))
    model.check_invertible(str(path))
    return model


def resolve_model(recipe: Recipe, model: Path | None, out: Path | None = None):
    """The model a stage should use: --model, the recipe's model key, or identify's output."""
    for candidate in (model, recipe.model):
        if candidate is not None:
            return load_model(Path(candidate)), Path(candidate)
    default = stage_dir(recipe, "identify", None if out is None else Path(out).parent / "identify")
    if (default / "model.yaml").is_file():
        return load_model(default / "model.yaml"), default / "model.yaml"
    return None, None

