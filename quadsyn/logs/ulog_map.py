"""ULog topic and field remapping: which topic and field of a log holds what the reader reads.

The ULog reader (:func:`quadsyn.logs.readers.read_ulog`) reads PX4's topic and field names
(``ULOG_FIELDS``). A log written by another firmware, a fork or a renamed uORB message names them
otherwise; the recipe then says where they are, per log or as the identify section's default::

    topics: {vehicle_local_position: vehicle_local_position_groundtruth}
    fields: {trajectory_setpoint: {vx: "velocity[0]", vy: "velocity[1]", vz: "velocity[2]"}}

Keys are always the names quadsyn reads; values the names in the file. PX4 v1.14 and later log
``trajectory_setpoint`` with ``velocity[0..2]`` instead of ``vx, vy, vz``: that layout is read
without a mapping (``ALIASES``).
"""

from __future__ import annotations

import contextlib
import io
import warnings

from ..errors import LogError

_SETPOINT = ("timestamp", "vx", "vy", "vz", "yawspeed")
# topic quadsyn reads -> the fields it reads of it (timestamps in microseconds)
ULOG_FIELDS = {
    "vehicle_local_position": ("timestamp", "x", "y", "z", "vx", "vy", "vz", "heading"),
    "vehicle_attitude": ("timestamp", "q[0]", "q[1]", "q[2]", "q[3]"),
    "trajectory_setpoint": _SETPOINT,
    "vehicle_local_position_setpoint": _SETPOINT,
    "vehicle_angular_velocity": ("timestamp", "xyz[0]", "xyz[1]", "xyz[2]"),   # optional
}
# field read -> the field that holds it in later PX4 versions, used when the first is absent
ALIASES = {"trajectory_setpoint": {"vx": "velocity[0]", "vy": "velocity[1]",
                                   "vz": "velocity[2]"}}


def file_topic(name: str, topics: dict) -> str:
    """The file's name of the topic quadsyn calls ``name``."""
    return topics.get(name, name)


def check_topic_map(source: str, topics: dict, key: str) -> dict:
    """``topics`` (quadsyn's topic -> the file's), each key a topic the reader reads and no two
    keys naming the same file topic; a LogError names the key."""
    seen: dict[str, str] = {}
    for name, target in topics.items():
        if name not in ULOG_FIELDS:
            raise LogError(f"{source}: {key} has unknown ULog topic '{name}' (quadsyn reads "
                           f"{', '.join(ULOG_FIELDS)})")
        if not isinstance(target, str) or not target:
            raise LogError(f"{source}: {key}.{name} should be a topic name of the log but is "
                           f"{target!r}")
        if target in seen:
            raise LogError(f"{source}: {key}.{name} and {key}.{seen[target]} both name topic "
                           f"{target}")
        seen[target] = name
    return dict(topics)


def check_field_map(source: str, fields: dict, key: str) -> dict:
    """``fields`` (quadsyn's topic -> {quadsyn's field -> the file's}), checked against
    ``ULOG_FIELDS``; a LogError names the key."""
    for name, mapping in fields.items():
        if name not in ULOG_FIELDS:
            raise LogError(f"{source}: {key} has unknown ULog topic '{name}' (quadsyn reads "
                           f"{', '.join(ULOG_FIELDS)})")
        if not isinstance(mapping, dict):
            raise LogError(f"{source}: {key}.{name} should map field names to the log's "
                           f"field names but is {mapping!r}")
        for field, target in mapping.items():
            if field not in ULOG_FIELDS[name]:
                raise LogError(f"{source}: {key}.{name} has unknown field '{field}' (quadsyn "
                               f"reads {', '.join(ULOG_FIELDS[name])} of {name})")
            if not isinstance(target, str) or not target:
                raise LogError(f"{source}: {key}.{name}.{field} should be a field name of the "
                               f"log but is {target!r}")
    return {n: dict(m) for n, m in fields.items()}


def field_sources(name: str, have, fields: dict) -> dict:
    """quadsyn's field -> the field of the log that holds it, for topic ``name`` whose fields in
    the log are ``have``: the recipe's mapping, else the field itself, else a later PX4's alias;
    a field found nowhere is left out."""
    mapped = fields.get(name, {})
    out = {}
    for f in ULOG_FIELDS.get(name, ()):
        if f in mapped:
            out[f] = mapped[f]
        elif f in have:
            out[f] = f
        elif ALIASES.get(name, {}).get(f) in have:
            out[f] = ALIASES[name][f]
    return out


def remap_fields(source: str, name: str, data: dict, fields: dict, key: str) -> dict:
    """One instance's field arrays under quadsyn's names (``data`` as pyulog gives it): the
    mapped fields renamed, the others kept. A mapped field the log lacks is a LogError."""
    for f, target in fields.get(name, {}).items():
        if target not in data:
            have = ", ".join(k for k in data if k != "timestamp")
            raise LogError(f"{source}: {key}.{name}.{f} names field '{target}', which the "
                           f"log's topic has not (it has {have})")
    sources = field_sources(name, data, fields)
    moved = {s for f, s in sources.items() if s != f}
    out = {k: v for k, v in data.items() if k not in moved}
    out.update({f: data[s] for f, s in sources.items()})
    return out


READ_BUDGET = 16                  # pyulog may read a file this many times over (+ 1 MiB), no more


class _Rereading(Exception):
    """pyulog read more than READ_BUDGET times the file: it is going round in circles."""


class _BoundedFile:
    """The ULog file as pyulog reads it, with a budget of bytes read. pyulog's recovery from a
    corrupt header seeks back by the size the header claims; at the end of a truncated file
    that is further back than it read, and it reads the same bytes for ever (pyulog 1.x,
    ``_read_file_definitions``). Every loop of pyulog reads, so a budget ends any of them."""

    def __init__(self, path):
        import os
        self._f = open(path, "rb")        # noqa: SIM115 (closed by pyulog, or by open_ulog)
        self._left = READ_BUDGET * os.fstat(self._f.fileno()).st_size + (1 << 20)

    def read(self, n=-1):
        data = self._f.read(n)
        self._left -= len(data) + 1       # + 1: a read at the end of the file costs too
        if self._left < 0:
            raise _Rereading
        return data

    def seek(self, offset, whence=0):
        return self._f.seek(offset, whence)

    def tell(self):
        return self._f.tell()

    def close(self):
        self._f.close()


def open_ulog(path, names: list[str] | None):
    """``pyulog.ULog(path, names)``, quiet and bounded: pyulog prints what it finds wrong on
    stdout (which would corrupt ``--json`` output) and reads on past corrupt bytes. Its words
    become one :class:`~quadsyn.logs.flightlog.DataWarning` when it found the file corrupt (the
    data read may then have gaps); a file it cannot read at all, or would read for ever
    (:class:`_BoundedFile`), is a :class:`LogError`."""
    from pyulog import ULog

    from .flightlog import DataWarning
    said = io.StringIO()
    try:
        f = _BoundedFile(path)
    except OSError as exc:
        raise LogError(f"{path}: cannot read it ({exc.strerror})") from None
    try:
        with contextlib.redirect_stdout(said):
            ulog = ULog(f, names)
    except _Rereading:
        raise LogError(f"{path}: not a readable ULog file (corrupt: its message headers lead "
                       "pyulog back over the same bytes again and again; the file is probably "
                       "truncated inside a damaged message)") from None
    except Exception as exc:  # pyulog raises bare Exceptions on corrupt files
        raise LogError(f"{path}: not a readable ULog file ({exc})") from None
    finally:
        f.close()
    if ulog.file_corruption:
        first = next((ln.strip() for ln in said.getvalue().splitlines() if ln.strip()), "")
        warnings.warn(f"{path}: pyulog found corrupt bytes and skipped them"
                      + (f" ({first[:120]})" if first else "")
                      + "; the data read may have gaps", DataWarning, stacklevel=2)
    return ulog
