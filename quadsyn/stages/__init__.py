"""The stages: identify, synthesize, validate, and run (all three through their artifacts)."""

from .identify import run_identify  # noqa: F401
from .run import run_all  # noqa: F401
from .synthesize import run_synthesize  # noqa: F401
from .validate import run_validate  # noqa: F401
