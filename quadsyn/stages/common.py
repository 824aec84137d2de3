"""What every stage shares: where its folder is, and how a velocity model is loaded."""

from __future__ import annotations

from pathlib import Path

from ..artifacts import read_yaml, resolve_artifact_path
from ..errors import RecipeError
from ..models.velocity import VelocityModel
from ..recipe import Recipe


def stage_dir(recipe: Recipe, stage: str, out: Path | None) -> Path:
    """The stage's folder: ``out`` or runs/<recipe>/<stage>."""
    return Path(out) if out is not None else Path("runs") / recipe.name / stage


def read_controller(path: Path, error=RecipeError) -> dict:
    """A synthesized controller YAML, its ``model_source.path`` resolved against the folder it
    was read from (written relative to it; absolute in artifacts of older versions)."""
    doc = read_yaml(path, error=error)
    src = doc.get("model_source")
    if isinstance(src, dict) and isinstance(src.get("path"), str) and src["path"]:
        doc["model_source"] = {**src, "path": str(resolve_artifact_path(src["path"],
                                                                         Path(path).parent))}
    return doc


def load_model(path: Path) -> VelocityModel:
    """A velocity model from a ``model.yaml``, checked."""
    model = VelocityModel.from_dict(read_yaml(path), str(path))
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

