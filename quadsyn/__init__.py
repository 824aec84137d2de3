"""quadsyn: flight logs -> identified models -> synthesized controllers -> validation.

The Python API (:mod:`quadsyn.api`) runs the command line's stages from a notebook or script::

    import quadsyn
    fit = quadsyn.identify_model("data/quickstart_flight.csv")      # or pandas DataFrames
    print(fit.params, fit.stderr)
    quadsyn.run("recipes/quickstart.yaml", out="runs/qs")
    metrics = quadsyn.read_metrics("runs/qs")

Errors are :class:`QuadsynError` subclasses naming the file, key or column. Importing quadsyn
imports none of its numerical modules; each function imports what it runs.
"""

from .api import (
    Identification,
    OptionError,
    export_controller,
    identify_model,
    inspect_log,
    load_recipe,
    read_controller,
    read_metrics,
    read_model,
    run,
    synthesize,
    validate,
)
from .errors import (
    ClusterError,
    DrawsFailed,
    LogError,
    ModelError,
    OutputError,
    QuadsynError,
    RecipeError,
    SynthesisError,
)

__version__ = "0.1.0"

__all__ = [
    "load_recipe", "identify_model", "synthesize", "validate", "run", "export_controller",
    "read_model", "read_controller", "read_metrics", "inspect_log",
    "Identification",
    "QuadsynError", "RecipeError", "LogError", "ModelError", "SynthesisError", "OutputError",
    "OptionError", "ClusterError", "DrawsFailed",
]
