"""Controller families; importing this registers every recipe ``type``."""

from . import (  # noqa: F401  motor level
    baseline,  # noqa: F401  kinematic, dynamic_compensation
    full_state_nmpc,
    linear_mpc,
    lyapunov_nmpc,  # noqa: F401
    offset_free_mpc,
    terminal_region_nmpc,  # noqa: F401  thrust/attitude level
)
from .base import REGISTRY, ControllerType, SynthesisContext, register  # noqa: F401
