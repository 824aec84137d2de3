"""quadsyn: flight logs -> identified models -> synthesized controllers -> validation.

The Python API (:mod:`quadsyn.api`) runs the command line's stages from a notebook or script::

    import quadsyn
    fit = quadsyn.identify("data/quickstart_flight.csv")      # or pandas DataFrames
    print(fit.params, fit.stderr)
    quadsyn.run("recipes/quickstart.yaml", out="runs/qs")
    metrics = quadsyn.read_metrics("runs/qs")

Errors are :class:`QuadsynError` subclasses naming the file, key or column. Importing quadsyn
imports none of its numerical modules; each function imports what it runs.
"""

import sys as _sys
import types as _types

from .api import (
    Identification,
    OptionError,
    export,
    identify,
    load_recipe,
    read_controller,
    read_metrics,
    read_model,
    run,
    synthesize,
    validate,
)
from .errors import LogError, ModelError, OutputError, QuadsynError, RecipeError, SynthesisError

__version__ = "0.1.0"

__all__ = [
    "load_recipe", "identify", "synthesize", "validate", "run", "export",
    "read_model", "read_controller", "read_metrics",
    "Identification",
    "QuadsynError", "RecipeError", "LogError", "ModelError", "SynthesisError", "OutputError",
    "OptionError",
]

# ``quadsyn.identify`` and ``quadsyn.export`` name both an API function and a subpackage. The
# name is a callable that is the function (``quadsyn.identify(logs)``, its signature and
# docstring) and, for any other attribute, the subpackage (``quadsyn.identify.fit``), so
# ``import quadsyn.identify.fit as fit`` and ``from quadsyn.export import ...`` keep working;
# quadsyn's module type keeps the import system from replacing it by the subpackage when the
# subpackage is first imported.


class _FunctionAndPackage:
    """An API function that also gives the attributes of the subpackage of its name."""

    def __init__(self, function, package):
        import functools
        functools.update_wrapper(self, function)
        self._package = package

    def __call__(self, *args, **kwargs):
        return self.__wrapped__(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__") or name == "_package":
            raise AttributeError(name)
        import importlib
        return getattr(importlib.import_module(self._package), name)

    def __repr__(self):
        return f"<quadsyn function {self.__name__} (and package {self._package})>"


identify = _FunctionAndPackage(identify, "quadsyn.identify")
export = _FunctionAndPackage(export, "quadsyn.export")
_SHARED_NAMES = frozenset({"identify", "export"})


class _Package(_types.ModuleType):
    def __setattr__(self, name, value):
        if name in _SHARED_NAMES and isinstance(value, _types.ModuleType):
            return                      # the subpackage stays reachable through the callable
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package
