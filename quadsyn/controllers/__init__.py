"""Controller families; importing this registers every recipe ``type``."""

from .base import REGISTRY, ControllerType, SynthesisContext, register  # noqa: F401
