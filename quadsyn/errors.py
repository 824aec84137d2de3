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


class ClusterError(QuadsynError):
    """A Dask scheduler that cannot run the sweep: not an address, refused, silent, without
    workers, or on other versions than this client (the message names the address)."""


class DrawsFailed(QuadsynError):
    """A sweep whose draws failed (more than allowed): its artifacts are written, the report
    lists the failures; the command line exits with ``exit_code`` (3), not 2."""

    exit_code = 3


class ReplayWarning(UserWarning):
    """A replay of a logged flight flies a controller whose law is not the one logged."""


class EnvironmentFault(QuadsynError):
    """The machine refused: a full disk, a folder that cannot be written or renamed, a cache
    path that is a file. Exit code 2 like bad input (the user fixes it, not quadsyn); the
    message names the path, the system's reason and what to do (:func:`environment_fault`)."""


_ADVICE = {
    "ENOSPC": "free space on that disk, or write elsewhere (--out)",
    "EDQUOT": "your disk quota is used up: free space, or write elsewhere (--out)",
    "EACCES": "make the folder writable for you, or write elsewhere (--out)",
    "EPERM": "the file or folder is protected (permissions, or an immutable flag: lsattr); "
             "lift it, or write elsewhere (--out)",
    "EROFS": "the file system is read-only: write elsewhere (--out)",
    "ENOTDIR": "a part of the path is a file, not a folder: choose another path",
    "EISDIR": "the path is a folder where a file is expected: choose another path",
    "ENOENT": "a part of the path does not exist: create it or choose another path",
    "EEXIST": "something is already there: move it or choose another path",
    "ENAMETOOLONG": "the path is too long for the file system: choose a shorter one",
    "EMFILE": "too many open files: raise the limit (ulimit -n) or run fewer at once",
    "EIO": "the disk reported an input/output error: check the device",
    "EBUSY": "the file or folder is in use: close what uses it and run again",
    "ENOTEMPTY": "the folder is not empty: move what is in it or choose another path",
}


def environment_fault(exc: OSError, doing: str, path=None, advice: str | None = None
                      ) -> EnvironmentFault:
    """``exc`` (an OSError of the machine) as one line: the path, what quadsyn was doing, the
    system's reason with its errno name, and what to do (``advice``, else by errno)."""
    import errno as _errno
    name = _errno.errorcode.get(exc.errno or 0, "")
    where = path if path is not None else (exc.filename if exc.filename is not None else "")
    if isinstance(where, bytes):
        where = where.decode("utf-8", "backslashreplace")
    reason = exc.strerror or type(exc).__name__
    tip = advice or _ADVICE.get(name, "check the path and the disk, then run again")
    head = f"{where}: " if where != "" else ""
    return EnvironmentFault(f"{head}cannot {doing}: {reason}{f' ({name})' if name else ''}; "
                            f"{tip}")
