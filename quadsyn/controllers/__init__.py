"""Controller families; importing this registers every recipe ``type``."""

from . import baseline  # noqa: F401  kinematic, dynamic_compensation
from . import lyapunov_nmpc  # noqa: F401
from . import full_state_nmpc, linear_mpc, offset_free_mpc  # noqa: F401  motor level
from . import terminal_region_nmpc  # noqa: F401  thrust/attitude level
from .base import REGISTRY, ControllerType, SynthesisContext, register  # noqa: F401
