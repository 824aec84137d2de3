"""Controller families; importing this registers every recipe ``type``."""

from . import baseline  # kinematic, dynamic_compensation
from . import flown_law  # the law recovered from a closed-loop log
from . import full_state_nmpc, linear_mpc, offset_free_mpc  # motor level
from . import lyapunov_nmpc  # velocity level
from . import terminal_region_nmpc  # thrust/attitude level
from .base import REGISTRY, Family, LoadContext, SynthesisContext, register, synthesize_entry
