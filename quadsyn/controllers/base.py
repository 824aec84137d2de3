"""The controller protocol shared by every family, and the registry of controller types.

A controller is built ready to use from its synthesis artifact (a CasADi solver is generated in
the constructor, not in a later ``setup()``) and is called as ``u = ctrl(t, x, ref)`` at its own
sampling period ``period`` [s]; the simulator holds ``u`` until the next sample. ``ref`` is a
:class:`quadsyn.sim.references.Reference`: ``ref.eval(t)`` returns position/yaw (x, y, z, psi) and
its first and second time derivatives, for scalar or array ``t``, so predictive controllers can
preview the reference over their horizon.

``diagnostics`` is a dict the controller refills at every step with scalars (``solve_time_s``,
``iterations``, ``status``, counters such as ``lyapunov_active``); the simulator records it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

LEVELS = ("velocity", "thrust_attitude", "motor")


class Controller(Protocol):
    name: str
    level: str
    period: float
    diagnostics: dict

    def reset(self) -> None: ...

    def __call__(self, t: float, x: np.ndarray, ref: Any) -> np.ndarray: ...


@dataclass(frozen=True)
class ControllerType:
    """One recipe ``type``: how to synthesize its artifact and how to build it from one.

    ``synthesize(spec, key, context) -> dict`` validates the recipe entry ``spec`` (its recipe
    path is ``key``, used in every error message), computes every synthesized quantity and
    returns the YAML-ready artifact including a ``certificate`` block. ``build(artifact,
    context) -> Controller`` makes the ready controller. ``context`` is a
    :class:`SynthesisContext`.
    """

    type: str
    level: str
    synthesize: Callable[[dict, str, SynthesisContext], dict]
    build: Callable[[dict, SynthesisContext], Controller]
    needs_model: bool = False


@dataclass
class SynthesisContext:
    """What a controller type may use besides its own recipe entry."""

    model: Any = None                 # VelocityModel or None
    artifacts: dict | None = None     # other controllers' artifacts by name (synthesized so far)
    vehicle: dict | None = None       # the recipe's vehicle block


REGISTRY: dict[str, ControllerType] = {}


def register(ctype: ControllerType) -> ControllerType:
    if ctype.level not in LEVELS:
        raise ValueError(f"unknown level {ctype.level!r}")
    REGISTRY[ctype.type] = ctype
    return ctype
