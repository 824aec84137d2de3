"""What a flight log holds, before a recipe is written for it (``quadsyn inspect``, ``check``).

:func:`inspect_log` summarizes one log as ``ulog_info`` or ``ros2 bag info`` would (its signals:
columns, variables or topics; duration; sample rates; gaps) and says what identify would read
from it: which signals it needs, under which name each is found, which are missing, and what the
reader itself concludes (:func:`quadsyn.logs.readers.read_log`, run on the log). :func:`probe`
finds the same needs from the log's names alone (a CSV's header, a MATLAB file's variables, the
topics of a ULog or bag): ``quadsyn check`` refuses a recipe whose log misses one.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..errors import LogError, QuadsynError
from .flightlog import (
    DESIRED,
    DESIRED_RATE,
    ETA,
    GAP_REFUSE,
    GAP_WARN,
    MU,
    MU_CMD,
    MU_REF,
    MU_WORLD,
)

FORMAT_NAMES = {"csv": "CSV", "mat": "MATLAB", "ulog": "PX4 ULog", "rosbag": "ROS bag"}
M100_NEEDS = ("h", "hp", "ul_ref", "um_ref", "un_ref", "w_ref")


def time_stats(t) -> dict:
    """Samples, span, median period and rate, the longest step and how many steps exceed
    GAP_WARN (and GAP_REFUSE) median steps, of the time stamps ``t`` [s] as logged."""
    t = np.asarray(t, float).ravel()
    t = t[np.isfinite(t)]
    out = {"samples": int(t.shape[0])}
    if t.shape[0] < 2:
        return out
    dt = np.diff(t)
    med = float(np.median(dt))
    k = int(np.argmax(dt))
    out.update(duration_s=float(t[-1] - t[0]), median_dt_s=med,
               rate_hz=1.0 / med if med > 0 else None, max_dt_s=float(dt[k]),
               max_dt_at_s=float(t[k] - t[0]), non_increasing=int(np.sum(dt <= 0)))
    if med > 0:
        out.update(gaps=int(np.sum(dt > GAP_WARN * med)),
                   long_gaps=int(np.sum(dt > GAP_REFUSE * med)))
    return out


def _need(role: str, signals, found, required: bool = True, note: str = "") -> dict:
    """One thing identify reads: ``signals`` (quadsyn's names) found as ``found`` (the log's
    names, None where absent)."""
    found = list(found)
    return {"role": role, "signals": list(signals), "found": found, "required": required,
            "ok": all(f is not None for f in found), "note": note}


def missing(needs: list[dict]) -> list[dict]:
    """The required needs not met."""
    return [n for n in needs if n["required"] and not n["ok"]]


# -- what identify needs, from the names a log holds ------------------------------------------
def csv_needs(columns, mapping: dict | None = None) -> list[dict]:
    """Needs of a CSV log whose header is ``columns`` (``mapping``: canonical -> column)."""
    mapping = mapping or {}
    have = set(map(str, columns))

    def find(names):
        return [mapping.get(c, c) if mapping.get(c, c) in have else None for c in names]
    body, world = find(MU), find(MU_WORLD)
    vel = (_need("velocity (body)", MU, body) if all(body) or not all(world) and any(body)
           else _need("velocity (world)", MU_WORLD, world))
    if not vel["ok"] and not any(body) and not any(world):
        vel["note"] = f"needs body {', '.join(MU)} or world {', '.join(MU_WORLD)}"
    out = [_need("time", ("t",), find(("t",))), _need("position/yaw", ETA, find(ETA)),
           vel, _need("commands", MU_REF, find(MU_REF))]
    for role, names in (("desired", DESIRED), ("desired rate", DESIRED_RATE),
                        ("kinematic command", MU_CMD)):
        out.append(_need(role, names, find(names), required=False))
    return out


def _ref_found(variables: dict, ref: str) -> str | None:
    from .matlab import _REF
    m = _REF.match(ref)
    if m is None or m.group(1) not in variables:
        return None
    shape = np.shape(variables[m.group(1)])
    rows = min(shape) if len(shape) == 2 else 1
    if m.group(2) is not None and int(m.group(2)) >= rows:
        return None
    return ref


def mat_needs(variables: dict, mapping: dict | None = None, time: str = "measured"
              ) -> list[dict]:
    """Needs of a MATLAB log with ``variables`` (name -> array); the M100 layout without a
    ``mapping``, the mapped signals with one."""
    names = {k: v for k, v in variables.items() if not k.startswith("__")}
    if not mapping:
        def var(n):
            return n if n in names else None
        tvar = "dt" if time == "measured" and "dt" in names else "t"
        note = "M100 layout (map another with variables:)"
        return [_need("time", (tvar,), [var(tvar)], note="measured: cumsum(dt); nominal: t"),
                _need("position/yaw", ETA, [f"h[{i}]" if var("h") else None for i in range(4)],
                      note=note),
                _need("velocity (world)", MU_WORLD,
                      [f"hp[{i}]" if var("hp") else None for i in range(4)], note=note),
                _need("commands", MU_REF, [var(n) for n in M100_NEEDS[2:]], note=note)]

    def find(cs):
        return [_ref_found(names, mapping[c]) if c in mapping else None for c in cs]
    tkey = "dt" if time == "measured" and "dt" in mapping else "t"
    body = all(c in mapping for c in MU)
    out = [_need("time", (tkey,), find((tkey,))), _need("position/yaw", ETA, find(ETA)),
           _need("velocity (body)", MU, find(MU)) if body
           else _need("velocity (world)", MU_WORLD, find(MU_WORLD)),
           _need("commands", MU_REF, find(MU_REF))]
    for role, cs in (("desired", DESIRED), ("desired rate", DESIRED_RATE),
                     ("kinematic command", MU_CMD)):
        if any(c in mapping for c in cs):
            out.append(_need(role, cs, find(cs), required=False))
    return out


def ulog_needs(fields_of: dict, topics: dict | None = None, fields: dict | None = None,
               instances: dict | None = None) -> list[dict]:
    """Needs of a ULog whose topics are ``fields_of`` (the log's topic name -> {multi_id: field
    names}); ``topics``, ``fields``, ``instances`` as in the recipe."""
    from .ulog_map import ULOG_FIELDS, field_sources, file_topic
    topics, fields, instances = topics or {}, fields or {}, instances or {}

    def topic(name):
        return file_topic(name, topics)

    def fields_found(name, wanted):
        inst = fields_of.get(topic(name))
        if not inst:
            return [None] * len(wanted)
        have = next(iter(inst.values())) if len(inst) == 1 or name not in instances \
            else inst.get(instances[name], ())
        src = field_sources(name, set(have), fields)
        return [f"{topic(name)}.{src[f]}" if f in src and src[f] in have else None
                for f in wanted]

    def instance_note(name):
        ids = sorted(fields_of.get(topic(name), {}))
        if len(ids) > 1 and name not in instances:
            return f"instances {ids}: choose one with instances: {{{name}: {ids[0]}}}"
        return ""
    lp = "vehicle_local_position"
    state = ("timestamp", "x", "y", "z", "vx", "vy", "vz")
    out = [_need("position/velocity", [f"{lp}.{f}" for f in state], fields_found(lp, state),
                 note=instance_note(lp))]
    heading = fields_found(lp, ("heading",))
    att = "vehicle_attitude"
    quat = ("timestamp", "q[0]", "q[1]", "q[2]", "q[3]")
    if heading[0] is not None:
        out.append(_need("yaw", [f"{lp}.heading"], heading))
    else:
        out.append(_need("yaw", [f"{att}.{f}" for f in quat], fields_found(att, quat),
                         note="vehicle_local_position has no heading"))
    av = "vehicle_angular_velocity"
    rates = ("timestamp", "xyz[0]", "xyz[1]", "xyz[2]")
    out.append(_need("yaw rate", [f"{av}.{f}" for f in rates], fields_found(av, rates),
                     required=False, note="with vehicle_attitude; else the heading's "
                                          "derivative"))
    sp_names = [n for n in ULOG_FIELDS if n.endswith("setpoint")]
    sp = next((n for n in sp_names if topic(n) in fields_of), None)
    cmd = ("timestamp", "vx", "vy", "vz")
    if sp is None:
        need = _need("commands", [topic(n) for n in sp_names], [None] * len(sp_names),
                     note="the velocity setpoints vx, vy, vz, yawspeed")
        need["any"] = True
        out.append(need)
    else:
        out.append(_need("commands", [f"{sp}.{f}" for f in cmd], fields_found(sp, cmd),
                         note=instance_note(sp)))
        out.append(_need("yaw rate command", [f"{sp}.yawspeed"], fields_found(sp, ("yawspeed",)),
                         required=False, note="0 when absent"))
    for n in out:
        if n["note"].startswith("instances"):
            n["ok"] = False
    return out


def bag_needs(connections: dict, topics: dict | None = None) -> list[dict]:
    """Needs of a ROS bag whose topics are ``connections`` (topic -> message type), for the
    recipe's ``topics`` roles; without them, the candidate topics of each role."""
    from .rosbag import _TYPES, ROLES
    topics = topics or {}
    if not topics:
        out = []
        for role in ROLES:
            cands = sorted(t for t, ty in connections.items() if ty in _TYPES[role])
            need = _need(role, [role], [None], required=role == "commands",
                         note=("candidates: " + ", ".join(cands)) if cands else
                         f"no topic of type {' or '.join(_TYPES[role])}")
            out.append(need)
        for n in out:
            n["unmapped"] = True
        guess = ", ".join(f"{k}: {v}" for k, v in suggest_topics(connections).items())
        out.insert(0, _need("topics mapping", ["topics"], [None],
                            note="a bag needs topics: {commands: ..., odometry: ...} (or pose "
                                 "and velocity)" + (f"; e.g. topics: {{{guess}}}" if guess
                                                    else "")))
        return out
    out = []
    for role, v in topics.items():
        if role not in ROLES:
            continue
        t = v["topic"] if isinstance(v, dict) else v
        t = t if t.startswith("/") else "/" + t
        ty = connections.get(t)
        ok_type = ty in _TYPES[role]
        note = "" if ty is None or ok_type else \
            f"type {ty}, should be {' or '.join(_TYPES[role])}"
        out.append(_need(role, [role], [t if ok_type else None],
                         note=note or ("" if ty else f"topic {t} is not in the bag")))
    have = {n["role"] for n in out}
    if "commands" not in have:
        out.append(_need("commands", ["commands"], [None], note="topics has no 'commands'"))
    if "odometry" not in have and not {"pose", "velocity"} <= have:
        out.append(_need("odometry", ["odometry"], [None],
                         note="topics needs 'odometry' or both 'pose' and 'velocity'"))
    return out


def suggest_topics(connections: dict) -> dict:
    """A ``topics:`` mapping for a bag when its topics leave one choice per role (commands: the
    one twist topic named like a setpoint or command; odometry: the one Odometry topic, else the
    one PoseStamped with the one other TwistStamped); empty otherwise."""
    def only(items):
        return items[0] if len(items) == 1 else None
    twists = [t for t, ty in connections.items() if ty.startswith("geometry_msgs/msg/Twist")]
    cmd = only([t for t in twists if "setpoint" in t or "cmd" in t])
    if cmd is None:
        return {}
    odo = only([t for t, ty in connections.items() if ty == "nav_msgs/msg/Odometry"])
    if odo is not None:
        return {"commands": cmd, "odometry": odo}
    pose = only([t for t, ty in connections.items() if ty == "geometry_msgs/msg/PoseStamped"])
    vel = only([t for t, ty in connections.items()
                if ty == "geometry_msgs/msg/TwistStamped" and t != cmd])
    return {"commands": cmd, "pose": pose, "velocity": vel} if pose and vel else {}


# -- reading the names (probe) and the data (inspect) -----------------------------------------
def _csv_header(path: Path) -> list[str]:
    import pandas as pd
    try:
        return [str(c) for c in pd.read_csv(path, nrows=0).columns]
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise LogError(f"{path}: not a readable CSV file ({str(exc).splitlines()[0]})") from None


def _ulog(path: Path, names: list[str] | None):
    from .ulog_map import open_ulog
    ulog = open_ulog(path, names)
    if not ulog.message_formats:          # pyulog reads past garbage without a word
        raise LogError(f"{path}: not a readable ULog file (it defines no message formats: "
                       "truncated or not written by a ULog logger)")
    return ulog


def _ulog_fields(ulog) -> dict:
    out: dict = {}
    for d in ulog.data_list:
        out.setdefault(d.name, {})[int(d.multi_id)] = [f.field_name for f in d.field_data]
    return out


def _bag(path: Path, messages: bool):
    """(storage description, topic -> type, topic -> receive times [ns])."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    from .rosbag import bag_path
    try:
        with AnyReader([bag_path(path)],
                       default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            types = {c.topic: c.msgtype for c in reader.connections}
            stamps: dict = {t: [] for t in types}
            if messages:
                for conn, stamp, _ in reader.messages():
                    stamps[conn.topic].append(stamp)
            kind = "ROS 1 bag" if path.is_file() and path.suffix.lower() == ".bag" \
                else "ROS 2 bag"
            return kind, types, stamps
    except LogError:
        raise
    except Exception as exc:   # rosbags raises its own error types for unreadable bags
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise LogError(f"{path}: not a readable ROS bag ({first})") from None


def _fmt(path: Path, fmt: str) -> str:
    from .readers import check_log_bytes, resolve_format
    if not (path.is_file() or path.is_dir()):
        raise LogError(f"{path}: no such log file (or ROS 2 bag folder)")
    fmt = resolve_format(path, fmt)
    check_log_bytes(path, fmt)
    return fmt


def probe(path, fmt: str = "auto", *, columns: dict | None = None,
          variables: dict | None = None, topics: dict | None = None,
          fields: dict | None = None, instances: dict | None = None,
          time: str = "measured") -> tuple[str, list[dict]]:
    """(format, needs) of a log from the names it holds, without reading its samples where the
    format allows (a CSV's header, a bag's topic list, a ULog's topics read).

    Parameters
    ----------
    path : str or Path
        The log (a file, or a ROS 2 bag folder).
    fmt : {'auto', 'csv', 'mat', 'ulog', 'rosbag'}
        The format (auto: from the name).
    columns, variables, topics, fields, instances : dict, optional
        The recipe's mappings for the log's format (the others are ignored).
    time : {'measured', 'nominal'}
        Which MATLAB time variable identify reads (``dt`` or ``t``).
    """
    path = Path(path)
    fmt = _fmt(path, fmt)
    if fmt == "csv":
        return fmt, csv_needs(_csv_header(path), columns)
    if fmt == "mat":
        from .matlab import load_mat
        return fmt, mat_needs(load_mat(path), variables, time)
    if fmt == "ulog":
        from .readers import ULOG_TOPICS
        from .ulog_map import file_topic
        names = [file_topic(n, topics or {}) for n in ULOG_TOPICS]
        return fmt, ulog_needs(_ulog_fields(_ulog(path, names)), topics, fields, instances)
    _, types, _ = _bag(path, messages=False)
    return fmt, bag_needs(types, topics)


def refusal(path, key: str, needs: list[dict]) -> str | None:
    """The one-line reason identify would refuse the log, from its unmet needs (None: none)."""
    gone = missing(needs)
    if not gone:
        return None
    n = gone[0]
    absent = [s for s, f in zip(n["signals"], n["found"]) if f is None]
    sep = " or " if n.get("any") else ", "
    what = f"{n['role']}: " + (f"missing {'topic ' if n.get('any') else ''}{sep.join(absent)}"
                               if absent else "not usable")
    return f"{path}: {key}: identify would refuse this log: {what}" + \
        (f" ({n['note']})" if n["note"] else "")


def check_entry(entry) -> None:
    """Refuse (LogError) a recipe's log entry (:class:`quadsyn.recipe.LogEntry`) whose log
    lacks a signal, variable, column or topic identify needs, naming the file, the entry's key
    and what is missing."""
    from .readers import format_topics, resolve_format
    path = Path(entry.path)
    fmt = resolve_format(path, entry.format)
    topics = format_topics(path, entry.topics, fmt, f"{entry.key}.topics",
                           "topics" in entry.explicit)
    _, needs = probe(path, fmt, columns=entry.columns, variables=entry.variables,
                     topics=topics, fields=getattr(entry, "fields", None),
                     instances=entry.instances, time=entry.time)
    why = refusal(path, entry.key, needs)
    if why is not None:
        raise LogError(why)


def _signal_rows_csv(path: Path):
    import pandas as pd

    from .readers import MAX_LOG_ROWS
    try:
        df = pd.read_csv(path, nrows=MAX_LOG_ROWS + 1)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise LogError(f"{path}: not a readable CSV file ({str(exc).splitlines()[0]})") from None
    rows = []
    for c in df.columns:
        numeric = pd.api.types.is_numeric_dtype(df[c])
        rows.append({"name": str(c), "type": str(df[c].dtype), "samples": int(df[c].size),
                     "missing": int(df[c].isna().sum()),
                     **({"min": float(df[c].min()), "max": float(df[c].max())}
                        if numeric and df[c].notna().any() else {})})
    t = df["t"].to_numpy(float) if "t" in df.columns and \
        pd.api.types.is_numeric_dtype(df["t"]) else None
    return rows, list(map(str, df.columns)), t


def _mat_rows(d: dict):
    rows = []
    for k, v in d.items():
        if k.startswith("__"):
            continue
        shape = list(np.shape(v)) if isinstance(v, np.ndarray) else []
        kind = v.dtype.kind if isinstance(v, np.ndarray) else ""
        what = {"U": "text", "S": "text", "O": "cell", "V": "struct"}.get(
            kind, str(v.dtype) if isinstance(v, np.ndarray) else type(v).__name__)
        if hasattr(v, "tocsr"):
            what, shape = "sparse", list(v.shape)
        rows.append({"name": k, "type": what, "shape": shape,
                     "samples": int(max(shape)) if shape and kind in "fiucb" else 0})
    return rows


def _mat_time(d: dict, variables: dict | None, time: str):
    """The time stamps identify would use, and how they are made."""
    from .matlab import _REF
    mapping = variables or {}

    def get(ref):
        m = _REF.match(ref or "")
        if m is None or m.group(1) not in d:
            return None
        v = d[m.group(1)]
        if not isinstance(v, np.ndarray) or v.dtype.kind not in "fiu" or v.size == 0:
            return None
        a = np.atleast_2d(np.asarray(v, float))
        a = a.T if a.shape[1] < a.shape[0] else a
        r = int(m.group(2) or 0)
        return a[r] if r < a.shape[0] else None
    dt_ref = mapping.get("dt", None if mapping else "dt")
    t_ref = mapping.get("t", None if mapping else "t")
    if time == "measured" and dt_ref and get(dt_ref) is not None:
        dt = get(dt_ref)
        return np.concatenate([[0.0], np.cumsum(dt[:-1])]), f"cumsum({dt_ref})"
    if t_ref and get(t_ref) is not None:
        return get(t_ref), t_ref
    return None, None


def _ulog_summary(path: Path):
    ulog = _ulog(path, None)
    rows = []
    spans = []
    for d in sorted(ulog.data_list, key=lambda d: (d.name, d.multi_id)):
        ts = np.asarray(d.data["timestamp"], float) * 1e-6
        st = time_stats(ts)
        rows.append({"name": d.name, "instance": int(d.multi_id), "messages": int(ts.shape[0]),
                     "fields": len(d.field_data) - 1, **_rate_part(st)})
        if ts.shape[0] >= 2:
            spans.append((ts[0], ts[-1]))
    info = {k: ulog.msg_info_dict[k] for k in ("sys_name", "ver_hw", "ver_sw_branch",
                                               "ver_sw_release", "sys_os_name")
            if k in ulog.msg_info_dict}
    info["dropouts"] = len(ulog.dropouts)
    info["dropout_ms"] = int(sum(d.duration for d in ulog.dropouts))
    start = ulog.start_timestamp * 1e-6
    end = max((b for _, b in spans), default=start)
    return rows, _ulog_fields(ulog), info, max(end - start, 0.0)


def _rate_part(st: dict) -> dict:
    keys = ("rate_hz", "max_dt_s", "gaps", "duration_s")
    return {k: st[k] for k in keys if k in st}


def inspect_log(path, fmt: str = "auto") -> dict:
    """A summary of one log: its format, signals, duration, rates and gaps, and what identify
    would read from it (as :func:`quadsyn.logs.readers.read_log` does without a recipe's
    mappings).

    Parameters
    ----------
    path : str or Path
        The log (a file, or a ROS 2 bag folder).
    fmt : {'auto', 'csv', 'mat', 'ulog', 'rosbag'}
        The format (auto: from the name).

    Returns
    -------
    dict
        ``path``, ``format``, ``kind`` (e.g. ``MATLAB v5``), ``duration_s``, ``time`` (the
        statistics of the time grid identify would use, :func:`time_stats`), ``signals`` (one
        row per column, variable or topic), ``info`` (what the file says of itself),
        ``identify`` (``needs``, ``missing``, and ``verdict``: ``reads`` or ``refuses`` with the
        reader's ``message`` and ``notes``).
    """
    path = Path(path)
    fmt = _fmt(path, fmt)
    info: dict = {}
    t = duration = None
    how = ""
    if fmt == "csv":
        signals, columns, t = _signal_rows_csv(path)
        needs, kind, how = csv_needs(columns), "CSV", "t"
    elif fmt == "mat":
        from .matlab import load_mat
        from .matlab_h5 import is_v73
        d = load_mat(path)
        kind = "MATLAB v7.3 (HDF5)" if is_v73(path) else "MATLAB v5"
        signals = _mat_rows(d)
        needs = mat_needs(d)
        t, how = _mat_time(d, None, "measured")
        header = d.get("__header__")
        if isinstance(header, bytes):
            info["header"] = header.decode("latin-1").strip()
    elif fmt == "ulog":
        signals, fields_of, info, duration = _ulog_summary(path)
        needs, kind = ulog_needs(fields_of), "PX4 ULog"
    else:
        kind, types, stamps = _bag(path, messages=True)
        signals = []
        for topic in sorted(types):
            ns = np.asarray(stamps[topic], np.int64)     # epoch ns: subtract, then float
            st = time_stats((ns - ns[:1]) * 1e-9)
            signals.append({"name": topic, "type": types[topic], "messages": st["samples"],
                            **_rate_part(st)})
        needs = bag_needs(types)
        every = [s for v in stamps.values() for s in v]
        duration = (max(every) - min(every)) * 1e-9 if every else 0.0
    out = {"path": str(path), "format": fmt, "kind": kind, "signals": signals, "info": info}
    if t is not None:
        out["time"] = {"from": how, **time_stats(t)}
        out["duration_s"] = out["time"].get("duration_s", 0.0)
    else:
        out["duration_s"] = None if duration is None else float(duration)
    out["identify"] = {"needs": needs, "missing": [n["role"] for n in missing(needs)],
                       **_verdict(path, fmt)}
    if fmt == "rosbag" and suggest_topics(types):
        topics = suggest_topics(types)
        out["identify"]["suggested"] = {"topics": topics, **_verdict(path, fmt, topics)}
    return out


def _verdict(path: Path, fmt: str, topics: dict | None = None) -> dict:
    """What the reader makes of the log: reads (with its repairs) or refuses (with why)."""
    from .readers import read_log
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            log = read_log(path, fmt, topics=topics)
        except QuadsynError as exc:
            return {"verdict": "refuses", "message": str(exc)}
    notes = list(log.notes) or [str(w.message) for w in caught]
    return {"verdict": "reads", "samples": log.n, "duration_s": log.duration, "notes": notes}


# -- the human page ---------------------------------------------------------------------------
def _num(v, unit: str = "", digits: int = 4) -> str:
    if v is None:
        return "-"
    return f"{v:.{digits}g}{unit}"


def render(summary: dict) -> list[str]:
    """The lines ``quadsyn inspect`` prints for a summary of :func:`inspect_log`."""
    s = summary
    span = "no time stamps identify knows" if s["duration_s"] is None else \
        f"{s['duration_s']:.2f} s"
    lines = [f"{s['path']}: {s['kind']}, {len(s['signals'])} {_noun(s['format'])}, {span}"]
    for k, v in s["info"].items():
        lines.append(f"  {k}: {v}")
    if "time" in s:
        st = s["time"]
        lines.append(f"  time ({st['from']}): {st['samples']} samples, median dt "
                     f"{_num(st.get('median_dt_s'), ' s')} ({_num(st.get('rate_hz'), ' Hz')}), "
                     f"largest dt {_num(st.get('max_dt_s'), ' s')} at "
                     f"{_num(st.get('max_dt_at_s'), ' s')}, {st.get('gaps', 0)} gap(s) > "
                     f"{GAP_WARN:g}x median, {st.get('long_gaps', 0)} > {GAP_REFUSE:g}x")
    lines.append(f"{_noun(s['format'])}:")
    lines += ["  " + _signal_line(s["format"], row) for row in s["signals"]]
    ident = s["identify"]
    lines.append("identify would read:")
    for n in ident["needs"]:
        found = _found_text(n)
        mark = "ok " if n["ok"] else ("-- " if not n["required"] else "MISSING ")
        lines.append(f"  {mark}{n['role']}: {found}" + (f"  [{n['note']}]" if n["note"] else ""))
    if ident["verdict"] == "reads":
        lines.append(f"identify: reads it ({ident['samples']} samples, "
                     f"{ident['duration_s']:.2f} s)")
        lines += [f"  note: {n}" for n in ident["notes"]]
    else:
        lines.append(f"identify: refuses it: {ident['message']}")
    sug = ident.get("suggested")
    if sug:
        flow = ", ".join(f"{k}: {v}" for k, v in sug["topics"].items())
        lines.append(f"with topics: {{{flow}}} identify "
                     + (f"reads it ({sug['samples']} samples, {sug['duration_s']:.2f} s)"
                        if sug["verdict"] == "reads" else f"refuses it: {sug['message']}"))
    return lines


def _found_text(n: dict) -> str:
    """The names a need is found under: ``topic.{a, b}`` when one ULog topic holds them all."""
    found = n["found"]
    heads = {f.split(".", 1)[0] for f in found if f is not None and "." in f}
    if len(found) > 1 and None not in found and len(heads) == 1 and \
            all("." in f for f in found):
        head = heads.pop()
        return f"{head}.{{{', '.join(f.split('.', 1)[1] for f in found)}}}"
    if n.get("unmapped"):
        return "not mapped"
    if n.get("any") and all(f is None for f in found):
        return " or ".join(n["signals"]) + ": missing"
    return ", ".join(f if f is not None else f"({sig}: missing)"
                     for sig, f in zip(n["signals"], found))


def _noun(fmt: str) -> str:
    return {"csv": "columns", "mat": "variables"}.get(fmt, "topics")


def _signal_line(fmt: str, r: dict) -> str:
    if fmt == "csv":
        rng = f" [{r['min']:.4g} .. {r['max']:.4g}]" if "min" in r else ""
        gone = f", {r['missing']} missing" if r["missing"] else ""
        return f"{r['name']:<18} {r['type']:<8} {r['samples']} rows{gone}{rng}"
    if fmt == "mat":
        shape = "x".join(map(str, r["shape"])) or "-"
        return f"{r['name']:<24} {shape:<10} {r['type']}"
    name = r["name"] + (f" [{r['instance']}]" if "instance" in r else "")
    what = f"{r['type']}  " if "type" in r else f"{r['fields']} fields  "
    rate = f"{_num(r.get('rate_hz'), ' Hz')}, largest dt {_num(r.get('max_dt_s'), ' s')}, " \
           f"{r.get('gaps', 0)} gap(s)" if r["messages"] >= 2 else "1 message" \
        if r["messages"] == 1 else "no messages"
    return f"{name:<40} {r['messages']:>7} msgs  {what}{rate}"
