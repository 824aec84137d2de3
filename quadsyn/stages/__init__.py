"""The stages: identify, synthesize, validate, and run (all three through their artifacts).

The entry points are imported when first asked for (PEP 562): a command that runs one stage
does not pay for the others' imports (identify's scipy.optimize and the readers, say).
"""

_ENTRY = {"run_identify": "identify", "run_all": "run", "run_synthesize": "synthesize",
          "run_validate": "validate"}
__all__ = sorted(_ENTRY)


def __getattr__(name):
    if name in _ENTRY:
        from importlib import import_module
        return getattr(import_module(f"{__name__}.{_ENTRY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
