"""User-facing errors.

Every error a user can cause (a bad recipe, an unreadable log, an argument out of range) is a
:class:`QuadsynError`. The command line turns it into exit code 2 and its one-line message; anything
else is an internal error (exit code 1).
"""


class QuadsynError(Exception):
    """Bad input: the message names the file, key or column and what was expected."""


class RecipeError(QuadsynError):
    """A recipe key is missing, unknown, or has a value of the wrong kind."""


class LogError(QuadsynError):
    """A flight log cannot be read or does not hold what identification needs."""


class ModelError(QuadsynError):
    """A model file is malformed or describes a model that cannot be used."""


class SynthesisError(QuadsynError):
    """A controller cannot be synthesized from its recipe (a lemma or condition fails)."""


class OutputError(QuadsynError):
    """An output folder that quadsyn may not write: a file, or a folder holding others' files."""


class ReplayWarning(UserWarning):
    """A replay of a logged flight flies a controller whose law is not the one logged."""
