"""ROS 1 (.bag) and ROS 2 (folder with metadata.yaml, .db3, .mcap) bags, read with ``rosbags``.

``topics:`` names which topic carries which group of canonical signals::

    commands   geometry_msgs/Twist or TwistStamped    -> u_l_ref, u_m_ref, u_n_ref, omega_ref
    odometry   nav_msgs/Odometry                      -> x, y, z, psi and the body velocity
    pose       PoseStamped or Odometry                -> x, y, z, psi
    velocity   TwistStamped (or Twist) or Odometry    -> the velocity (world frame by default)
    desired    PoseStamped or Odometry                -> x_d, y_d, z_d, psi_d (optional)

A value is a topic name, or ``{topic: ..., frame: body | world}`` for a twist topic (commands
default to ``body``, velocity TwistStamped to ``world``; an Odometry twist is always in its child
frame, the body). Either ``odometry`` or ``pose`` with ``velocity`` must be given.

Conventions (mavros): the local frame is ENU, which is quadsyn's z-up world frame (x east, yaw
from x); body twists are FLU, which is quadsyn's body frame (u_l forward, u_m left, u_n up) up to
the tilt. A measured body twist is rotated with the full attitude R(q) to the world frame, and
the reader's world -> body step then rotates it back with the yaw alone, so the velocity is the
heading-frame velocity the model uses. The yaw rate is the Euler rate of eq. R1,
psi_dot = (q sin(phi) + r cos(phi)) / cos(theta), from the body rates (p, q, r) (a world-frame
angular velocity is first rotated into the body with R(q)'). A command twist is taken as it is:
``frame: body`` maps (linear.x, linear.y, linear.z, angular.z) to (u_l_ref, u_m_ref, u_n_ref,
omega_ref); ``frame: world`` rotates linear.x, linear.y by Rz(psi)' with the yaw at the command.

Time: the header stamp where the message has one, else the bag's receive time. The log's grid is
the command times; the state topics are interpolated linearly onto it (yaw unwrapped first,
orientations by Slerp, which is blind to the q / -q sign a bag may flip between samples) and
commands outside the state's time span dropped.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import LogError
from .flightlog import FlightLog, make_flight_log

ROLES = ("commands", "odometry", "pose", "velocity", "desired")
_TWIST = ("geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped")
_POSE = ("geometry_msgs/msg/PoseStamped", "nav_msgs/msg/Odometry")
_TYPES = {"commands": _TWIST, "odometry": ("nav_msgs/msg/Odometry",), "pose": _POSE,
          "velocity": (*_TWIST, "nav_msgs/msg/Odometry"), "desired": _POSE}
FRAMES = ("body", "world")


def bag_path(path: Path) -> Path:
    """The path ``rosbags`` opens: a ROS 1 file, or the folder of a ROS 2 bag."""
    if path.is_dir():
        if not (path / "metadata.yaml").is_file():
            raise LogError(f"{path}: a ROS 2 bag folder needs its metadata.yaml")
        return path
    if path.suffix.lower() in (".db3", ".mcap"):
        if not (path.parent / "metadata.yaml").is_file():
            raise LogError(f"{path}: a ROS 2 bag is read from its folder with metadata.yaml, "
                           f"which {path.parent} does not have")
        return path.parent
    return path


def parse_topics(topics: dict, source: str, key: str) -> dict:
    """role -> (topic, frame) with the defaults filled in; LogError names the key."""
    out = {}
    for role, v in topics.items():
        if role not in ROLES:
            raise LogError(f"{source}: {key} has unknown role '{role}' (expected one of "
                           f"{', '.join(ROLES)})")
        frame = "body" if role == "commands" else "world"
        if isinstance(v, dict):
            extra = set(v) - {"topic", "frame"}
            if extra or "topic" not in v:
                raise LogError(f"{source}: {key}.{role} should be a topic name or "
                               f"{{topic, frame}} but is {v!r}")
            frame, v = v.get("frame", frame), v["topic"]
            if frame not in FRAMES:
                raise LogError(f"{source}: {key}.{role}.frame is {frame!r} but should be one of "
                               f"{', '.join(FRAMES)}")
        if not isinstance(v, str) or not v:
            raise LogError(f"{source}: {key}.{role} should be a topic name but is {v!r}")
        out[role] = (v if v.startswith("/") else "/" + v, frame)
    if "commands" not in out:
        raise LogError(f"{source}: {key} has no 'commands' topic (velocity setpoints, "
                       "e.g. mavros/setpoint_velocity/cmd_vel_unstamped)")
    if "odometry" not in out and not ("pose" in out and "velocity" in out):
        raise LogError(f"{source}: {key} needs 'odometry' (nav_msgs/Odometry) or both 'pose' "
                       "and 'velocity' topics")
    return out


def read_rosbag(path: Path, topics: dict, key: str = "identify.topics") -> FlightLog:
    """Read a ROS 1 or ROS 2 bag into a :class:`FlightLog` (see the module docstring)."""
    source = str(path)
    roles = parse_topics(topics or {}, source, key)
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    wanted = {t for t, _ in roles.values()}
    try:
        with AnyReader([bag_path(path)],
                       default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            have = {c.topic: c.msgtype for c in reader.connections}
            for role, (topic, _) in roles.items():
                if topic not in have:
                    raise LogError(f"{source}: {key}.{role}: topic {topic} is not in the bag "
                                   f"(it has {', '.join(sorted(have)) or 'no topics'})")
                if have[topic] not in _TYPES[role]:
                    raise LogError(f"{source}: {key}.{role}: topic {topic} has message type "
                                   f"{have[topic]} but should be "
                                   f"{' or '.join(_TYPES[role])}")
            msgs = {t: [] for t in wanted}
            conns = [c for c in reader.connections if c.topic in wanted]
            for conn, stamp, raw in reader.messages(connections=conns):
                msgs[conn.topic].append((stamp, reader.deserialize(raw, conn.msgtype)))
    except LogError:
        raise
    except Exception as exc:   # rosbags raises its own error types for unreadable bags
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise LogError(f"{source}: not a readable ROS bag ({first})") from None
    series = {}
    for role, (topic, _) in roles.items():
        if not msgs[topic]:
            raise LogError(f"{source}: {key}.{role}: topic {topic} has no messages")
    origin = min(_stamp(m[0][1], m[0][0]) for m in msgs.values())
    for role, (topic, _) in roles.items():
        series[role] = _series(source, key, role, topic, msgs[topic], have[topic], origin)
    return _assemble(source, roles, series)


def _stamp(msg, receive_ns: int) -> int:
    """Nanoseconds (integers: a float of epoch seconds would round to 0.2 us)."""
    h = getattr(msg, "header", None)
    if h is None:
        return int(receive_ns)
    return int(h.stamp.sec) * 1_000_000_000 + int(h.stamp.nanosec)


def _series(source, key, role, topic, msgs, msgtype, origin: int) -> dict:
    """Stamps [s after ``origin`` ns] and the fields of one topic as arrays."""
    ns = np.array([_stamp(m, s) - origin for s, m in msgs], dtype=np.int64)
    dt = np.diff(ns)
    if np.any(dt <= 0):
        k = int(np.flatnonzero(dt <= 0)[0])
        raise LogError(f"{source}: {key}.{role}: topic {topic} has non-increasing stamps: "
                       f"message {k + 1} at {ns[k + 1] * 1e-9:.9f} s follows "
                       f"{ns[k] * 1e-9:.9f} s (after the bag's first stamp)")
    t = ns * 1e-9
    out = {"t": t}
    if msgtype == "nav_msgs/msg/Odometry":
        out["pose"] = [m.pose.pose for _, m in msgs]
        out["twist"] = [m.twist.twist for _, m in msgs]
        out["twist_frame"] = "body"                 # nav_msgs: twist in child_frame_id
    elif msgtype == "geometry_msgs/msg/PoseStamped":
        out["pose"] = [m.pose for _, m in msgs]
    else:
        out["twist"] = [getattr(m, "twist", m) for _, m in msgs]
    if "pose" in out:
        out["p"] = np.array([[q.position.x, q.position.y, q.position.z] for q in out["pose"]])
        quat = np.array([[q.orientation.w, q.orientation.x, q.orientation.y, q.orientation.z]
                         for q in out["pose"]])
        norm = np.linalg.norm(quat, axis=1)
        if np.any(norm < 1e-9):
            k = int(np.flatnonzero(norm < 1e-9)[0])
            raise LogError(f"{source}: {key}.{role}: topic {topic} message {k} has a zero "
                           "orientation quaternion")
        out["q"] = quat / norm[:, None]
    if "twist" in out:
        out["lin"] = np.array([[w.linear.x, w.linear.y, w.linear.z] for w in out["twist"]])
        out["ang"] = np.array([[w.angular.x, w.angular.y, w.angular.z] for w in out["twist"]])
    return out


def rotation(q: np.ndarray) -> np.ndarray:
    """Rotation matrices body -> world of unit quaternions (w, x, y, z), shape (N, 3, 3)."""
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], 1)


def yaw(q: np.ndarray) -> np.ndarray:
    """ZYX yaw of unit quaternions (w, x, y, z): atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))."""
    w, x, y, z = q.T
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def euler_yaw_rate(q: np.ndarray, omega_body: np.ndarray) -> np.ndarray:
    """psi_dot = (q sin(phi) + r cos(phi)) / cos(theta) from body rates (p, q, r)   (eq. R1)."""
    w, x, y, z = q.T
    phi = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    theta = np.arcsin(np.clip(2 * (w * y - x * z), -1.0, 1.0))
    return (omega_body[:, 1] * np.sin(phi) + omega_body[:, 2] * np.cos(phi)) / np.cos(theta)


def slerp(t: np.ndarray, ts: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z) at times ``t`` by spherical linear interpolation of the
    orientations ``q`` stamped ``ts`` (scipy's Slerp: along the shorter arc between neighbours,
    so q and -q, the same orientation, interpolate alike). ``t`` outside [ts[0], ts[-1]] takes
    the end value.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Times to interpolate at [s].
    ts : ndarray, shape (m,)
        Increasing stamps of ``q`` [s].
    q : ndarray, shape (m, 4)
        Unit quaternions, scalar first.
    """
    from scipy.spatial.transform import Rotation, Slerp
    if ts.shape[0] == 1:
        return np.repeat(q[:1], t.shape[0], axis=0)
    rot = Slerp(ts, Rotation.from_quat(q[:, [1, 2, 3, 0]]))(np.clip(t, ts[0], ts[-1]))
    return rot.as_quat()[:, [3, 0, 1, 2]]


def _interp(t, ts, values):
    return np.column_stack([np.interp(t, ts, v) for v in np.atleast_2d(values.T)])


def _assemble(source: str, roles: dict, s: dict) -> FlightLog:
    cmd = s["commands"]
    pose = s.get("pose", s.get("odometry"))
    vel = s.get("velocity", s.get("odometry"))
    t = cmd["t"]
    lo = max(pose["t"][0], vel["t"][0])
    hi = min(pose["t"][-1], vel["t"][-1])
    keep = (t >= lo - 1e-9) & (t <= hi + 1e-9)
    notes = []
    if not np.all(keep):
        notes.append(f"{int((~keep).sum())} command(s) outside the state topics' time span "
                     "dropped")
    t, lin_c, ang_c = t[keep], cmd["lin"][keep], cmd["ang"][keep]
    if t.shape[0] == 0:
        raise LogError(f"{source}: the commands ({roles['commands'][0]}) and the state topics "
                       "do not overlap in time")
    psi_p = np.unwrap(yaw(pose["q"]))
    q = slerp(t, pose["t"], pose["q"])
    psi = np.interp(t, pose["t"], psi_p)
    eta = np.column_stack([_interp(t, pose["t"], pose["p"]), psi])

    lin, ang = _interp(t, vel["t"], vel["lin"]), _interp(t, vel["t"], vel["ang"])
    frame = vel.get("twist_frame", roles.get("velocity", (None, "world"))[1])
    R = rotation(q)
    if frame == "body":
        v_w = np.einsum("nij,nj->ni", R, lin)         # body -> world with the full attitude
        omega_b = ang
    else:
        v_w = lin
        omega_b = np.einsum("nji,nj->ni", R, ang)     # R' omega_world
    v_world = np.column_stack([v_w, euler_yaw_rate(q, omega_b)])

    if roles["commands"][1] == "world":
        c, si = np.cos(psi), np.sin(psi)
        mu_ref = np.column_stack([c * lin_c[:, 0] + si * lin_c[:, 1],
                                  -si * lin_c[:, 0] + c * lin_c[:, 1], lin_c[:, 2], ang_c[:, 2]])
    else:
        mu_ref = np.column_stack([lin_c, ang_c[:, 2]])
    desired = None
    if "desired" in s:
        d = s["desired"]
        desired = np.column_stack([_interp(t, d["t"], d["p"]),
                                   np.interp(t, d["t"], np.unwrap(yaw(d["q"])))])
    return make_flight_log(source, t, eta, mu_ref, v_world=v_world, notes=tuple(notes),
                           desired=desired)
