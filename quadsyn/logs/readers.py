"""Readers for CSV, MATLAB, PX4 ULog and ROS bag flight logs; each returns a :class:`FlightLog`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import LogError
from .flightlog import (
    DESIRED,
    DESIRED_RATE,
    ETA,
    MAX_LOG_ROWS,
    MU,
    MU_CMD,
    MU_REF,
    MU_WORLD,
    FlightLog,
    make_flight_log,
    optional_groups,
)

FORMATS = ("auto", "csv", "mat", "ulog", "rosbag")
_SUFFIX = {".csv": "csv", ".mat": "mat", ".ulg": "ulog", ".bag": "rosbag", ".mcap": "rosbag",
           ".db3": "rosbag"}
# The work a log may ask for is bounded before it is parsed (issue 20): a log larger than
# MAX_LOG_BYTES is refused from its size alone (a stat), and a CSV or the header of a binary
# log whose sampled blocks hold bytes no such file has (NUL, control bytes) is refused from
# those blocks (SNIFF_BLOCKS reads of SNIFF_BLOCK_BYTES: milliseconds, whatever the size).
# MAX_LOG_BYTES: MAX_LOG_ROWS rows of a wide CSV (20 columns of ~25 characters, ~500 bytes a
# row, a 10 h flight at 30 Hz); the largest MATLAB or ULog flight of that length is smaller.
MAX_LOG_BYTES = 512 * 2 ** 20
SNIFF_BLOCK_BYTES = 4096
SNIFF_BLOCKS = 16              # the first block, the last, and 14 spread evenly between
CONTROL_MAX = 0.01             # fraction of control bytes (other than tab, CR, LF) a text has
_TEXT_BYTES = bytes(range(32, 256)) + b"\t\n\r"
_MAPPING_FORMAT = {"columns": ("csv",), "variables": ("mat",), "topics": ("rosbag", "ulog"),
                   "instances": ("ulog",), "fields": ("ulog",)}


def read_entry(entry) -> FlightLog:
    """Read one :class:`quadsyn.recipe.LogEntry` (a log with its own layout).

    The recipe-level ``columns``/``variables``/``topics``/``instances`` are defaults that apply
    to the logs of their format; a mapping given on the entry itself must fit the entry's format.
    """
    fmt = resolve_format(Path(entry.path), entry.format)
    for m in entry.explicit:
        if fmt not in _MAPPING_FORMAT[m]:
            raise LogError(f"{entry.path}: {entry.key}.{m} applies to "
                           f"{' and '.join(_MAPPING_FORMAT[m])} logs but this log is {fmt}")
    topics = format_topics(entry.path, entry.topics, fmt, f"{entry.key}.topics",
                           "topics" in entry.explicit)
    return read_log(entry.path, fmt, entry.columns if fmt == "csv" else None, entry.time,
                    variables=entry.variables if fmt == "mat" else None,
                    topics=topics if fmt in ("rosbag", "ulog") else None,
                    instances=entry.instances if fmt == "ulog" else None, key=entry.key,
                    instances_key=f"{entry.key}.instances" if "instances" in entry.explicit
                    else "identify.instances",
                    fields=getattr(entry, "fields", None) if fmt == "ulog" else None)


def format_topics(path, topics: dict | None, fmt: str, key: str, explicit: bool) -> dict:
    """The part of a ``topics`` mapping that applies to a log of format ``fmt``: ROS bag roles
    for a bag, ULog topic names for a ULog (the two sets of keys are disjoint, so one
    identify-level default serves both). A key of the other format given on the log's own
    entry is a LogError."""
    from .rosbag import ROLES
    from .ulog_map import ULOG_FIELDS
    topics = topics or {}
    own = ROLES if fmt == "rosbag" else ULOG_FIELDS if fmt == "ulog" else ()
    other = [k for k in topics if k not in own]
    if explicit and other:
        what = ("ROS bag roles (" + ", ".join(ROLES) + ")" if fmt == "rosbag" else
                "ULog topics quadsyn reads (" + ", ".join(ULOG_FIELDS) + ")")
        raise LogError(f"{path}: {key}.{other[0]} does not apply to this {fmt} log: its topics "
                       f"map {what}")
    return {k: v for k, v in topics.items() if k in own}


def resolve_format(path: Path, fmt: str) -> str:
    if fmt != "auto":
        return fmt
    if path.is_dir() and (path / "metadata.yaml").is_file():
        return "rosbag"                                   # a ROS 2 bag folder
    found = _SUFFIX.get(path.suffix.lower())
    if found is None:
        raise LogError(f"{path}: cannot tell the format from suffix '{path.suffix}' "
                       "(expected .csv, .mat, .ulg, .bag, .mcap or .db3, or set identify.format)")
    return found


def read_log(path, fmt: str = "auto", columns: dict | None = None,
             time: str = "measured", variables: dict | None = None, topics: dict | None = None,
             instances: dict | None = None, key: str = "identify",
             instances_key: str | None = None, fields: dict | None = None) -> FlightLog:
    """Read one flight log.

    Parameters
    ----------
    path : str or Path
    fmt : {'auto', 'csv', 'mat', 'ulog', 'rosbag'}
        ``auto`` chooses by the file's suffix.
    columns : dict, optional
        CSV only: canonical name -> column name in the file.
    variables : dict, optional
        MATLAB only: canonical name -> variable name, ``"var[row]"`` for a matrix row.
    topics : dict, optional
        ROS bags: role -> topic (see :mod:`quadsyn.logs.rosbag`); ULog: the topic quadsyn
        reads -> the log's topic (see :mod:`quadsyn.logs.ulog_map`).
    fields : dict, optional
        ULog only: topic quadsyn reads -> {field quadsyn reads -> the log's field}.
    instances : dict, optional
        ULog only: topic name -> multi_id of the instance to read (see :func:`read_ulog`).
    key, instances_key : str
        The recipe keys named in messages: of the entry, and of ``instances`` (default
        ``<key>.instances``; ``identify.instances`` for ``--log``).
    time : {'measured', 'nominal'}
        ``measured`` uses the logged timestamps (MATLAB: ``cumsum(dt)``); ``nominal`` the
        nominal grid (MATLAB: ``t``; CSV and ULog have only measured time).
    """
    path = Path(path)
    if not (path.is_file() or (path.is_dir() and (path / "metadata.yaml").is_file())):
        if path.is_dir():
            raise LogError(f"{path}: is a folder, not a log file (a ROS 2 bag folder holds a "
                           "metadata.yaml)")
        if path.exists():
            raise LogError(f"{path}: is not a regular file (expected a flight log)")
        raise LogError(f"{path}: no such log file (or ROS 2 bag folder)")
    fmt = resolve_format(path, fmt)
    check_log_bytes(path, fmt)
    if instances and fmt != "ulog":
        raise LogError(f"{path}: identify.instances applies to PX4 ULog files only")
    if time == "nominal" and fmt != "mat":
        raise LogError(f"{path}: {key}.time is nominal, but a {fmt} log has only measured time "
                       "stamps (nominal applies to MATLAB logs with a t variable); use measured")
    if fmt == "csv":
        return read_csv(path, columns or {})
    if columns:
        raise LogError(f"{path}: identify.columns applies to CSV logs only")
    if fmt == "mat":
        from .matlab import read_mat
        return read_mat(path, time, variables, key=f"{key}.variables")
    if variables:
        raise LogError(f"{path}: identify.variables applies to MATLAB logs only")
    if topics and fmt not in ("rosbag", "ulog"):
        raise LogError(f"{path}: identify.topics applies to ROS bags and ULog files only")
    if fields and fmt != "ulog":
        raise LogError(f"{path}: identify.fields applies to ULog files only")
    if fmt == "ulog":
        if instances_key is None:                  # --log takes the recipe's key
            instances_key = f"{'identify' if key == '--log' else key}.instances"
        base = "identify" if key == "--log" else key
        return read_ulog(path, instances or {}, key=instances_key, topics=topics,
                         fields=fields, map_key=base)
    if fmt == "rosbag":
        from .rosbag import read_rosbag
        return read_rosbag(path, topics or {}, key=f"{key}.topics")
    raise LogError(f"{path}: unknown format {fmt!r} (expected one of {', '.join(FORMATS)})")


def check_log_bytes(path: Path, fmt: str) -> None:
    """Refuse, before parsing, a log larger than MAX_LOG_BYTES (a ROS 2 bag folder: its files
    together) and one whose sampled blocks are not what its format holds: a CSV with NUL or
    control bytes, a binary log whose first block is all NUL bytes."""
    files = [path] if path.is_file() else [q for q in path.rglob("*") if q.is_file()]
    size = sum(q.stat().st_size for q in files)
    if size > MAX_LOG_BYTES:
        raise LogError(f"{path}: is {size / 2 ** 20:,.0f} MB, more than the "
                       f"{MAX_LOG_BYTES // 2 ** 20} MB quadsyn reads in one log (about "
                       f"{MAX_LOG_ROWS:,} rows of a wide CSV); cut the flight into pieces or "
                       "keep only the signals identify needs")
    if not path.is_file() or size == 0:
        return
    last = max(size - SNIFF_BLOCK_BYTES, 0)
    offsets = sorted({last * i // (SNIFF_BLOCKS - 1) for i in range(SNIFF_BLOCKS)})
    with open(path, "rb") as fh:
        for off in offsets if fmt == "csv" else [0]:
            fh.seek(off)
            block = fh.read(SNIFF_BLOCK_BYTES)
            if fmt != "csv":
                if block and not block.strip(b"\0"):
                    raise LogError(f"{path}: starts with {len(block)} NUL bytes: not a {fmt} "
                                   "file (an unwritten or zero-filled file?)")
                return
            if b"\0" in block:
                at = off + block.index(b"\0")
                raise LogError(f"{path}: holds NUL bytes (the first sampled at byte "
                               f"{at:,}): not a text CSV file (binary "
                               "data, or a file preallocated and never written)")
            control = len(block.translate(None, _TEXT_BYTES))
            if control > CONTROL_MAX * len(block):
                raise LogError(f"{path}: {control} of {len(block)} bytes at byte {off:,} are "
                               "control characters: not a text CSV file")


def read_csv(path: Path, columns: dict) -> FlightLog:
    """CSV with a header; canonical column names, or others mapped by ``columns``. At most
    MAX_LOG_ROWS rows are parsed: a longer log is refused without reading the rest."""
    try:
        df = pd.read_csv(path, nrows=MAX_LOG_ROWS + 1)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise LogError(f"{path}: not a readable CSV file ({str(exc).splitlines()[0]})") from None
    if len(df) > MAX_LOG_ROWS:
        raise LogError(f"{path}: has more than {MAX_LOG_ROWS:,} rows, the most quadsyn reads "
                       "in one log; cut the flight into pieces (or resample it)")
    known = ("t", *ETA, *MU, *MU_WORLD, *MU_REF, *DESIRED, *DESIRED_RATE, *MU_CMD)
    for canon, col in columns.items():
        if canon not in known:
            from ..checks import hint_or_choices, short
            raise LogError(f"{path}: identify.columns maps unknown canonical name "
                           f"{short(canon)} ({hint_or_choices(canon, known)})")
        if col not in df.columns:
            raise LogError(f"{path}: identify.columns.{canon} names column '{col}', which the "
                           f"file does not have (it has {', '.join(map(str, df.columns[:12]))})")
    df = df.rename(columns={v: k for k, v in columns.items()})

    def cols(names, required=True):
        missing = [c for c in names if c not in df.columns]
        if missing and required:
            raise LogError(f"{path}: missing column '{missing[0]}' (needs {', '.join(names)}; "
                           "map other names with identify.columns)")
        if missing:
            return None
        try:
            return df[list(names)].to_numpy(dtype=float)
        except ValueError:
            bad = next(c for c in names if not pd.api.types.is_numeric_dtype(df[c]))
            raise LogError(f"{path}: column '{bad}' holds non-numeric values") from None

    t = cols(("t",))[:, 0]
    eta, mu_ref = cols(ETA), cols(MU_REF)
    mu, vw = cols(MU, required=False), cols(MU_WORLD, required=False)
    if mu is None and vw is None:
        raise LogError(f"{path}: missing velocity columns: needs body-frame "
                       f"{', '.join(MU)} or world-frame {', '.join(MU_WORLD)}")
    desired = cols(DESIRED, required=False)       # a tracking flight's x_d, y_d, z_d, psi_d
    extra = {field: cols(names) for field, names in
             optional_groups(path, set(df.columns), "identify.columns").items()}
    return make_flight_log(str(path), t, eta, mu_ref, mu=mu,
                           v_world=None if mu is not None else vw, desired=desired, **extra)


_SETPOINT_TOPICS = ("trajectory_setpoint", "vehicle_local_position_setpoint")
RATES_TOPIC = "vehicle_angular_velocity"       # optional: the yaw rate from the gyro
ULOG_TOPICS = ("vehicle_local_position", "vehicle_attitude", *_SETPOINT_TOPICS, RATES_TOPIC)


def read_ulog(path: Path, instances: dict | None = None,
              key: str = "identify.instances", topics: dict | None = None,
              fields: dict | None = None, map_key: str = "identify") -> FlightLog:
    """PX4 ULog: state from vehicle_local_position (+ vehicle_attitude), commands from setpoints.

    PX4 is NED with yaw from north; quadsyn's world frame is ENU-like with z up. Positions and
    velocities are mapped x_enu = y_ned, y_enu = x_ned, z = -z_ned, psi = pi/2 - psi_ned. The
    setpoints are resampled onto the state's time grid by zero-order hold (a setpoint holds until
    the next) and their world-frame velocities rotated into the body frame with the same
    sample's yaw. The yaw rate is the Euler rate of the body rates of vehicle_angular_velocity
    where the log has them and vehicle_attitude (:func:`ulog_yaw_rate`), else the derivative of
    the heading.

    A ULog may hold several instances of a topic (``multi_id`` 0, 1, ...: two estimators, a
    second publisher). ``instances`` (recipe key ``identify.instances``, or per log) maps a topic
    name to the ``multi_id`` to read; a topic the reader needs that has several instances and is
    not named there is refused, naming the instances found (see :func:`flight_log_from_ulog`).

    ``topics`` (the topic quadsyn reads -> the log's) and ``fields`` (topic -> {field -> the
    log's field}) say where a log names them otherwise (:mod:`quadsyn.logs.ulog_map`; recipe
    keys ``<map_key>.topics`` and ``<map_key>.fields``).
    """
    from .ulog_map import check_field_map, check_topic_map, file_topic, open_ulog, remap_fields
    topics = check_topic_map(str(path), topics or {}, f"{map_key}.topics")
    fields = check_field_map(str(path), fields or {}, f"{map_key}.fields")
    wanted = {file_topic(n, topics): n for n in ULOG_TOPICS}
    ulog = open_ulog(path, list(wanted))
    found: dict[str, dict[int, dict]] = {}
    for d in ulog.data_list:
        if d.name in wanted:
            found.setdefault(wanted[d.name], {})[int(d.multi_id)] = d.data
    for name, target in topics.items():
        if name not in found and name in ULOG_TOPICS:
            raise LogError(f"{path}: {map_key}.topics.{name} names topic {target}, which the "
                           "log does not have (quadsyn inspect lists its topics)")
    found = {name: {i: remap_fields(str(path), name, data, fields, f"{map_key}.fields")
                    for i, data in inst.items()} for name, inst in found.items()}
    return flight_log_from_ulog(str(path), found, instances, key)


def _instance(source: str, topics: dict, name: str, instances: dict, key: str) -> dict:
    """The field arrays of the chosen instance of topic ``name``.

    ``topics[name]`` is either one instance's fields (a mapping of field name -> array) or a
    mapping multi_id -> fields. With several instances, ``instances[name]`` must choose one.
    """
    found = topics[name]
    if not all(isinstance(k, int) for k in found):
        found = {0: found}                               # one instance given directly
    ids = sorted(found)
    listed = ", ".join(map(str, ids))
    if name in instances:
        want = instances[name]
        if want not in found:
            raise LogError(f"{source}: {key}.{name} is {want} but the log has instance(s) "
                           f"{listed} of {name}")
        return found[want]
    if len(ids) > 1:
        raise LogError(f"{source}: topic {name} has instances {listed} (multi_id) and quadsyn "
                       f"will not guess which one to fit on: choose one with {key}: "
                       f"{{{name}: {ids[0]}}}")
    return found[ids[0]]


def flight_log_from_ulog(source: str, topics: dict, instances: dict | None = None,
                         key: str = "identify.instances") -> FlightLog:
    """Convert ULog topic data to a FlightLog.

    Parameters
    ----------
    source : str
        The file (named in every message).
    topics : dict
        Topic name -> its fields (field name -> array, as pyulog gives), or topic name ->
        {multi_id: fields} when the log holds instances of it.
    instances : dict, optional
        Topic name -> the multi_id to read; needed for every topic read that has several.
    key : str
        The recipe key of ``instances`` (named in the messages).
    """
    instances = instances or {}
    for name, want in instances.items():
        if name in ULOG_TOPICS and name not in topics:
            raise LogError(f"{source}: {key}.{name} is {want} but the log has no topic {name}")
    if "vehicle_local_position" not in topics:
        raise LogError(f"{source}: missing topic vehicle_local_position (position and velocity)")
    lp = _instance(source, topics, "vehicle_local_position", instances, key)
    sp_name = next((n for n in _SETPOINT_TOPICS if n in topics), None)
    if sp_name is None:
        raise LogError(f"{source}: no velocity setpoints: missing topics "
                       f"{' and '.join(_SETPOINT_TOPICS)}, so there are no commands to identify "
                       "from")
    sp = _instance(source, topics, sp_name, instances, key)
    for name, fields in (("vehicle_local_position", ("timestamp", "x", "y", "z", "vx", "vy",
                                                     "vz")),
                         (sp_name, ("timestamp", "vx", "vy", "vz"))):
        data = lp if name == "vehicle_local_position" else sp
        missing = [f for f in fields if f not in data]
        if missing:
            raise LogError(f"{source}: topic {name} has no field {missing[0]} (needs "
                           f"{', '.join(fields)})")
    t = np.asarray(lp["timestamp"], float) * 1e-6
    if "heading" in lp:
        psi_ned = np.asarray(lp["heading"], float)
    elif "vehicle_attitude" in topics:
        att = _instance(source, topics, "vehicle_attitude", instances, key)
        missing = [f for f in ("timestamp", "q[0]", "q[1]", "q[2]", "q[3]") if f not in att]
        if missing:
            raise LogError(f"{source}: topic vehicle_attitude has no field {missing[0]} (needs "
                           "timestamp and q[0] .. q[3])")
        q0, q1, q2, q3 = (np.asarray(att[f"q[{i}]"], float) for i in range(4))
        yaw = np.arctan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2 ** 2 + q3 ** 2))
        ta, first = np.unique(np.asarray(att["timestamp"], float) * 1e-6, return_index=True)
        psi_ned = np.interp(t, ta, np.unwrap(yaw[first]))   # np.interp needs increasing ta
    else:
        raise LogError(f"{source}: no yaw: vehicle_local_position has no heading and topic "
                       "vehicle_attitude is missing")
    psi = np.pi / 2 - np.unwrap(psi_ned)
    eta = np.column_stack([lp["y"], lp["x"], -np.asarray(lp["z"], float), psi])
    psi_rate, rate_note = ulog_yaw_rate(source, topics, instances, key, t, psi)
    v_world = np.column_stack([lp["vy"], lp["vx"], -np.asarray(lp["vz"], float), psi_rate])

    ts = np.asarray(sp["timestamp"], float) * 1e-6
    if ts.shape[0] == 0:
        raise LogError(f"{source}: topic {sp_name} holds no messages")
    idx = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, None)   # zero-order hold
    vx_w, vy_w = np.asarray(sp["vy"], float)[idx], np.asarray(sp["vx"], float)[idx]
    vz_w = -np.asarray(sp["vz"], float)[idx]
    yawspeed = -np.asarray(sp["yawspeed"], float)[idx] if "yawspeed" in sp else np.zeros_like(t)
    c, s = np.cos(psi), np.sin(psi)
    mu_ref = np.column_stack([c * vx_w + s * vy_w, -s * vx_w + c * vy_w, vz_w, yawspeed])
    before = t < ts[0]
    if np.any(before):
        t, eta, v_world, mu_ref = t[~before], eta[~before], v_world[~before], mu_ref[~before]
    notes = [f"commands from {sp_name}", rate_note]
    notes += [f"{n} instance {instances[n]}" for n in ULOG_TOPICS if n in instances]
    return make_flight_log(source, t, eta, mu_ref, v_world=v_world, notes=tuple(notes))


def _fields(source: str, name: str, data: dict, fields: tuple) -> None:
    missing = [f for f in fields if f not in data]
    if missing:
        raise LogError(f"{source}: topic {name} has no field {missing[0]} (needs "
                       f"{', '.join(fields)})")


def ulog_yaw_rate(source: str, topics: dict, instances: dict, key: str, t: np.ndarray,
                  psi: np.ndarray) -> tuple[np.ndarray, str]:
    """The ENU yaw rate on the state's times ``t``, and a note saying where it came from.

    With vehicle_angular_velocity (body rates p, q, r, FRD) and vehicle_attitude in the log it
    is the Euler yaw rate psi_dot_ned = (q sin(phi) + r cos(phi)) / cos(theta) (eq. R1; roll
    and pitch from the attitude, interpolated onto the rates' stamps by Slerp), linearly
    interpolated onto ``t``, and psi_dot = -psi_dot_ned (psi = pi/2 - psi_ned). Samples
    outside the rates' time span, and logs without both topics, take the derivative of the
    heading ``psi`` (:func:`_yaw_rate`).

    Parameters
    ----------
    source : str
        The file (named in every message).
    topics : dict
        The ULog topics, as :func:`flight_log_from_ulog` takes them.
    instances : dict
        Topic name -> the multi_id to read.
    key : str
        The recipe key of ``instances``.
    t : ndarray, shape (N,)
        The state's times [s].
    psi : ndarray, shape (N,)
        The ENU yaw on ``t``, unwrapped [rad].
    """
    from .rosbag import euler_yaw_rate, slerp
    rate = _yaw_rate(t, psi)
    if RATES_TOPIC not in topics or "vehicle_attitude" not in topics:
        return rate, ("yaw rate differentiated from the heading (the log has no "
                      f"{RATES_TOPIC if RATES_TOPIC not in topics else 'vehicle_attitude'})")
    av = _instance(source, topics, RATES_TOPIC, instances, key)
    att = _instance(source, topics, "vehicle_attitude", instances, key)
    _fields(source, RATES_TOPIC, av, ("timestamp", "xyz[0]", "xyz[1]", "xyz[2]"))
    _fields(source, "vehicle_attitude", att, ("timestamp", "q[0]", "q[1]", "q[2]", "q[3]"))
    tr, first = np.unique(np.asarray(av["timestamp"], float) * 1e-6, return_index=True)
    ta, a_first = np.unique(np.asarray(att["timestamp"], float) * 1e-6, return_index=True)
    if tr.shape[0] < 2 or ta.shape[0] < 1:
        return rate, f"yaw rate differentiated from the heading ({RATES_TOPIC} is empty)"
    pqr = np.column_stack([np.asarray(av[f"xyz[{i}]"], float)[first] for i in range(3)])
    q = np.column_stack([np.asarray(att[f"q[{i}]"], float)[a_first] for i in range(4)])
    norm = np.linalg.norm(q, axis=1)
    good = np.isfinite(pqr).all(axis=1)
    if not np.all(norm > 1e-9) or good.sum() < 2:
        raise LogError(f"{source}: topic vehicle_attitude holds a zero or non-finite "
                       f"quaternion, or {RATES_TOPIC} non-finite rates")
    ned = euler_yaw_rate(slerp(tr[good], ta, q / norm[:, None]), pqr[good])
    inside = (t >= tr[good][0]) & (t <= tr[good][-1])
    rate[inside] = -np.interp(t[inside], tr[good], ned)
    where = "" if inside.all() else (f"; {int((~inside).sum())} sample(s) outside its time "
                                     "span differentiated from the heading")
    return rate, f"yaw rate from {RATES_TOPIC} and vehicle_attitude{where}"


def _yaw_rate(t: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """d psi / dt on the distinct timestamps, repeated for duplicated ones.

    Differentiating across a zero time step would give inf and NaN; :func:`make_flight_log`
    drops the duplicated samples afterwards and says so, so the derivative is taken where
    time advances and the duplicates just carry their first sample's value.
    """
    if t.shape[0] < 2:
        return np.zeros_like(t)
    tu, first, inverse = np.unique(t, return_index=True, return_inverse=True)
    if tu.shape[0] < 2:
        return np.zeros_like(t)
    return np.gradient(psi[first], tu)[inverse]
