"""The simulation plants a scenario can fly, and their initial states: one registry.

``PLANTS`` maps a recipe's ``plant`` type to a :class:`PlantKind`: the spec of the plant's
options, the controller level it accepts, and the spec of a scenario's ``initial`` state for it.
Both specs are parsed when the recipe is loaded; ``plant_spec.make(source)`` builds the plant
at validate time and ``initial_spec.state(plant)`` gives its state vector. A new plant is one
spec class (with ``make``), one initial-state class (with ``state``) and one registry line.

Plants: ``model`` (the identified velocity model of :mod:`quadsyn.models.velocity`),
``translational`` (:mod:`quadsyn.models.translational`), ``rigid_body``
(:mod:`quadsyn.models.rigid_body`, optionally with a constant motor bias).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ..checks import check_file, check_vector
from ..errors import RecipeError
from ..models import rigid_body as rb
from ..models import translational as tm
from ..spec import Spec, internal, number, option, parse_typed, required, text, vector


@dataclass(frozen=True)
class PlantSource:
    """What building a plant may read besides its spec (the ``model`` plant needs it)."""

    key: str = "plant"
    recipe_model: Path | None = None                  # the recipe's ``model:`` file
    controller_models: Mapping[str, dict] = field(default_factory=dict)   # name -> model dict


def _within(v: np.ndarray, key: str, limit: float) -> np.ndarray:
    if np.any(np.abs(v) > limit):
        raise RecipeError(f"{key} = {v.tolist()} is beyond a flight's range (|value| at most "
                          f"{limit:g})")
    return v


# -- the identified velocity model ------------------------------------------------------------
@dataclass(frozen=True)
class VelocityInitial(Spec):
    """``initial: {eta: [x, y, z, psi], mu: [u_l, u_m, u_n, omega]}`` (mu defaults to 0)."""

    eta: np.ndarray = required(lambda v, k: _within(check_vector(v, k, 4), k, 1e4))
    mu: np.ndarray = option(vector(4), np.zeros(4))

    def state(self, plant=None) -> np.ndarray:
        """The state vector; a second-order model (``plant.j2``) starts without acceleration."""
        x = np.concatenate([self.eta, self.mu])
        if getattr(plant, "j2", None) is not None:
            return np.concatenate([x, np.zeros(4)])
        return x


@dataclass(frozen=True)
class ModelPlantSpec(Spec):
    """``plant: model`` or ``{type: model, path: model.yaml}`` (relative to the recipe)."""

    kind: ClassVar = "model"
    extra_keys: ClassVar = ("type",)
    path: str | None = option(text(), None)
    resolved: Path | None = internal()

    def check(self, key, ctx):
        if self.path is None:
            return None
        path = Path(self.path)
        base = getattr(ctx, "base_dir", None)
        if base is not None and not path.is_absolute():
            path = Path(base) / path
        check_file(path, f"{key}.path", "a model.yaml")
        return self.replace(resolved=path)

    def make(self, source: PlantSource):
        """The model named here, else the recipe's, else the one the scenario's controllers
        were synthesized for (never a stale identify folder found by its default path)."""
        from ..artifacts import read_yaml
        from ..models.velocity import VelocityModel
        path = self.resolved or source.recipe_model
        if path is not None:
            model = VelocityModel.from_dict(read_yaml(path), str(path))
            model.check_invertible(str(path))
            return model
        for name, doc in source.controller_models.items():
            return VelocityModel.from_dict(doc, f"controller {name}")
        raise RecipeError(f"{source.key}: plant 'model' needs a velocity model (the scenario's "
                          "path, the recipe's model key, or a velocity controller built on one)")


# -- the translational (thrust/attitude) model ------------------------------------------------
@dataclass(frozen=True)
class TranslationalInitial(Spec):
    """``initial: {position: [x, y, z], velocity: [vx, vy, vz]}`` (velocity defaults to 0)."""

    position: np.ndarray = required(vector(3))
    velocity: np.ndarray = option(vector(3), np.zeros(3))

    def state(self, plant=None) -> np.ndarray:
        return np.concatenate([self.position, self.velocity])


@dataclass(frozen=True)
class TranslationalPlantSpec(Spec):
    """``plant: {type: translational, psi, T_limit, eps_c_deg, g}``."""

    kind: ClassVar = "translational"
    extra_keys: ClassVar = ("type",)
    psi: float = option(number(), 0.0)
    T_limit: float = option(number(positive=True), 2 * tm.G)
    eps_c_deg: float = option(number(positive=True), 10.0)
    g: float = option(number(positive=True), tm.G)

    def make(self, source: PlantSource) -> tm.TranslationalPlant:
        return tm.TranslationalPlant(self.psi, self.T_limit, self.eps_c_deg, self.g)


# -- the rigid-body (motor) model ---------------------------------------------------------------
@dataclass(frozen=True)
class RigidBodyInitial(Spec):
    """``initial: {position, yaw | yaw_deg, velocity, attitude: [roll, pitch], rates}`` (radians;
    missing entries are zero)."""

    position: np.ndarray = option(vector(3), np.zeros(3))
    yaw: float | None = option(number(), None)
    yaw_deg: float | None = option(number(), None)
    velocity: np.ndarray = option(vector(3), np.zeros(3))
    attitude: np.ndarray = option(vector(2), np.zeros(2))
    rates: np.ndarray = option(vector(3), np.zeros(3))

    def check(self, key, ctx):
        if self.yaw is not None and self.yaw_deg is not None:
            raise RecipeError(f"{key}: give yaw or yaw_deg, not both")
        if np.any(np.abs(self.attitude) >= np.pi / 2):
            raise RecipeError(f"{key}.attitude should stay within +-90 degrees (radians) but is "
                              f"{self.attitude.tolist()}")

    def state(self, plant=None) -> np.ndarray:
        x = np.zeros(12)
        x[9:12], x[6:9], x[3:5], x[0:3] = self.position, self.velocity, self.attitude, self.rates
        x[5] = np.deg2rad(self.yaw_deg) if self.yaw_deg is not None else (self.yaw or 0.0)
        return x


def _airframe(value, key):
    rb.airframe_from_spec(value, key)
    return value


@dataclass(frozen=True)
class RigidBodyPlantSpec(Spec):
    """``plant: rigid_body`` or ``{type: rigid_body, airframe, input_bias: [4] | thrust_bias}``.

    ``thrust_bias`` is a fraction of the hover input added to every motor (``-0.1``: the motors
    give 10 % less than hover thrust for the hover command).
    """

    kind: ClassVar = "rigid_body"
    extra_keys: ClassVar = ("type",)
    airframe: Any = option(_airframe, "default")
    input_bias: np.ndarray | None = option(vector(4), None)
    thrust_bias: float | None = option(number(), None)

    def check(self, key, ctx):
        if self.input_bias is not None and self.thrust_bias is not None:
            raise RecipeError(f"{key}: give input_bias or thrust_bias, not both")
        rb.trim(rb.airframe_from_spec(self.airframe, f"{key}.airframe"), key=f"{key}.airframe")

    def make(self, source: PlantSource) -> rb.RigidBodyPlant:
        key = f"{source.key}.airframe"
        af = rb.airframe_from_spec(self.airframe, key)
        bias = self.input_bias
        if self.thrust_bias is not None:
            bias = self.thrust_bias * rb.trim(af, key=key)[1]
        return rb.RigidBodyPlant(af, bias, key=key)


# -- the registry -------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlantKind:
    """One recipe plant ``type``: its options, the level it takes, its initial state."""

    spec: type[Spec]
    level: str
    initial: type[Spec]


PLANTS: dict[str, PlantKind] = {
    "model": PlantKind(ModelPlantSpec, "velocity", VelocityInitial),
    "translational": PlantKind(TranslationalPlantSpec, "thrust_attitude", TranslationalInitial),
    "rigid_body": PlantKind(RigidBodyPlantSpec, "motor", RigidBodyInitial),
}


def parse_plant(value, key: str, ctx=None) -> Spec:
    """A scenario's ``plant`` (a type name or a mapping with ``type``) parsed into its spec."""
    return parse_typed({k: p.spec for k, p in PLANTS.items()}, value, key, ctx)


def initial_state(kind: str, value, key: str, plant=None) -> np.ndarray:
    """The state vector of plant ``kind`` (``plant`` itself when its state size depends on it)
    from an ``initial`` mapping (parsed and checked)."""
    return PLANTS[kind].initial.parse(value, key).state(plant)
