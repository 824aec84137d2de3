"""The ``simulate_log`` section of a recipe: its spec, parsed at load time.

:mod:`quadsyn.recipe` parses the section into :class:`SimulateLogConfig`;
:mod:`quadsyn.stages.simulate_log` flies it. The section names a velocity-level plant (any of
:data:`quadsyn.sim.plants.PLANTS` with its options), the excitation (random-amplitude square
waves per axis), the duration, the nominal log rate, the timing jitter of the logging loop,
white measurement noise and the seed.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .checks import short
from .errors import RecipeError
from .sim.plants import parse_plant, plant_initial, plant_level
from .spec import (
    Spec,
    TypedSpec,
    described,
    integer,
    internal,
    nested,
    number,
    option,
    required,
    text,
    vector,
)


@dataclass(frozen=True)
class ExcitationSpec(TypedSpec):
    """``excitation:``: per axis a level uniform in [-amplitude, amplitude] held for a time
    uniform in ``hold_s``, then the next (``type: square_wave``, the only one)."""

    amplitude: np.ndarray = option(vector(4, nonnegative=True), np.array([0.7, 0.7, 0.5, 1.0]),
                                   doc="largest command level per axis (u_l, u_m, u_n, omega)",
                                   unit="m/s, rad/s")
    hold_s: np.ndarray = option(vector(2, positive=True), np.array([2.0, 5.0]),
                                doc="[shortest, longest] time a level is held", unit="s")

    def check(self, key, ctx):
        if self.hold_s[0] > self.hold_s[1]:
            raise RecipeError(f"{key}.hold_s should be [shortest, longest] but is "
                              f"{self.hold_s.tolist()}")


@dataclass(frozen=True)
class NoiseSpec(Spec):
    """``noise:``: white measurement noise on the logged signals."""

    position_std_m: float = option(number(nonnegative=True), 0.0,
                                   doc="white noise on x, y, z (standard deviation)", unit="m")
    yaw_std_rad: float = option(number(nonnegative=True), 0.0,
                                doc="white noise on psi (standard deviation)", unit="rad")
    velocity_std_mps: float = option(number(nonnegative=True), 0.02,
                                     doc="white noise on u_l, u_m, u_n (standard deviation)",
                                     unit="m/s")
    yaw_rate_std_rps: float = option(number(nonnegative=True), 0.01,
                                     doc="white noise on omega (standard deviation)", unit="rad/s")


@described("mapping", "type: square_wave (the only one)", spec=ExcitationSpec)
def _excitation(value, key):
    if isinstance(value, dict) and value.get("type", "square_wave") != "square_wave":
        raise RecipeError(f"{key}.type should be square_wave but is {short(value.get('type'))}")
    return ExcitationSpec.parse(value, key)


_plant = described("string or mapping", "a plant type or {type, options}")(lambda v, k: v)
_initial = described("mapping", "the plant's initial-state keys")(lambda v, k: v)


@dataclass(frozen=True)
class SimulateLogConfig(Spec):
    """The ``simulate_log`` section: a scripted square-wave flight on a velocity-level plant,
    written as a canonical CSV log that ``quadsyn identify`` reads."""

    out: str = required(text(), doc="the CSV log to write (relative to the recipe's folder)")
    plant: Any = option(_plant, {"type": "rigid_body", "interface": "velocity"},
                        doc="the velocity-level plant flown (see Plants)")
    excitation: ExcitationSpec = option(_excitation, ExcitationSpec(),
                                        doc="the commanded excitation")
    duration_s: float = option(number(positive=True), 60.0, doc="length of the log", unit="s")
    rate_hz: float = option(number(positive=True), 30.0, doc="nominal logging rate", unit="Hz")
    jitter: float = option(number(nonnegative=True), 0.1,
                           doc="relative spread of the logging interval (below 0.9)")
    noise: NoiseSpec = option(nested(NoiseSpec), NoiseSpec(),
                              doc="white measurement noise on the logged signals")
    seed: int = option(integer(minimum=0), 0, doc="seed of the excitation, jitter and noise")
    initial: Any = option(_initial, {"eta": [0.0, 0.0, 5.0, 0.3]},
                          doc="the initial state, by name as for the plant's scenarios")
    dt: float = option(number(positive=True), 0.005, doc="integration step", unit="s")
    resolved_out: Path | None = internal()

    def check(self, key, ctx):
        plant = parse_plant(self.plant, f"{key}.plant", ctx)
        if plant_level(plant) != "velocity":
            raise RecipeError(f"{key}.plant: a simulated log needs a velocity-level plant "
                              f"(model, or rigid_body with interface velocity) but "
                              f"'{plant.kind}' takes {plant_level(plant)} inputs")
        if getattr(plant, "sensors", None) is not None:
            raise RecipeError(f"{key}.plant.sensors: give the log's measurement noise as "
                              f"{key}.noise")
        if self.jitter >= 0.9:
            raise RecipeError(f"{key}.jitter = {self.jitter:g} should be below 0.9 (a relative "
                              "spread of the logging interval)")
        if self.duration_s * self.rate_hz < 20:
            raise RecipeError(f"{key}: duration_s * rate_hz should give at least 20 samples")
        initial = plant_initial(plant).parse(self.initial, f"{key}.initial", ctx)
        out = Path(self.out)
        base = getattr(ctx, "base_dir", None)
        if base is not None and not out.is_absolute():
            out = Path(base) / out
        return self.replace(plant=plant, initial=initial, resolved_out=out)
