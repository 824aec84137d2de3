"""ROS bags written here with rosbags itself, read back against a CSV twin of the same samples."""

import subprocess
import sys

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from quadsyn.errors import LogError
from quadsyn.logs.readers import read_log
from quadsyn.logs.rosbag import euler_yaw_rate, rotation, slerp, yaw
from quadsyn.synthetic import synthetic_flight, to_csv_frame

CMD = "/mavros/setpoint_velocity/cmd_vel_unstamped"
ODOM = "/mavros/local_position/odom"
POSE = "/mavros/local_position/pose"
VEL = "/mavros/local_position/velocity_local"
T0 = 1_700_000_000            # a wall-clock epoch [s], as real bags have (times below are after it)
TOPICS = {"commands": CMD, "odometry": ODOM}


def quat_zyx(phi, theta, psi):
    """(w, x, y, z) of Rz(psi) Ry(theta) Rx(phi), independent of the reader's formulas."""
    cr, sr, cp, sp, cy, sy = (f(a / 2) for a in (phi, theta, psi) for f in (np.cos, np.sin))
    return np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], -1)


class Msgs:
    def __init__(self, store):
        self.ts = get_typestore(store)
        self.ros1 = store == Stores.ROS1_NOETIC
        T = self.ts.types
        self.T = T

    def time(self, t):
        ns = int(round(t * 1e9))
        return self.T["builtin_interfaces/msg/Time"](sec=T0 + ns // 1_000_000_000,
                                                     nanosec=ns % 1_000_000_000)

    def header(self, t, frame="map"):
        kw = {"seq": 0} if self.ros1 else {}
        return self.T["std_msgs/msg/Header"](stamp=self.time(t), frame_id=frame, **kw)

    def vec(self, v):
        return self.T["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def twist(self, lin, ang):
        return self.T["geometry_msgs/msg/Twist"](linear=self.vec(lin), angular=self.vec(ang))

    def pose(self, p, q):
        T = self.T
        return T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=float(p[0]), y=float(p[1]), z=float(p[2])),
            orientation=T["geometry_msgs/msg/Quaternion"](w=float(q[0]), x=float(q[1]),
                                                          y=float(q[2]), z=float(q[3])))

    def odom(self, t, p, q, lin, ang):
        T = self.T
        return T["nav_msgs/msg/Odometry"](
            header=self.header(t), child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=self.pose(p, q),
                                                           covariance=np.zeros(36)),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=self.twist(lin, ang),
                                                             covariance=np.zeros(36)))

    def pose_stamped(self, t, p, q):
        return self.T["geometry_msgs/msg/PoseStamped"](header=self.header(t), pose=self.pose(p, q))

    def twist_stamped(self, t, lin, ang):
        return self.T["geometry_msgs/msg/TwistStamped"](header=self.header(t),
                                                        twist=self.twist(lin, ang))

    def raw(self, msg, msgtype):
        return self.ts.serialize_ros1(msg, msgtype) if self.ros1 \
            else self.ts.serialize_cdr(msg, msgtype)


def write_bag(path, ros, streams, storage="sqlite3"):
    """streams: topic -> (msgtype, [(receive time s, msg), ...])."""
    store = Stores.ROS1_NOETIC if ros == 1 else Stores.ROS2_HUMBLE
    m = Msgs(store)
    if ros == 1:
        from rosbags.rosbag1 import Writer
        writer = Writer(path)
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer
        writer = Writer(path, version=9, storage_plugin=StoragePlugin[storage.upper()])
    with writer:
        for topic, (msgtype, items) in streams.items():
            conn = writer.add_connection(topic, msgtype, typestore=m.ts)
            for t, msg in items:
                writer.write(conn, T0 * 1_000_000_000 + int(round(t * 1e9)), m.raw(msg, msgtype))
    return path


def flight_streams(d, ros, layout="odometry", commands_stamped=False):
    """The samples of a synthetic flight as mavros topics (level attitude)."""
    m = Msgs(Stores.ROS1_NOETIC if ros == 1 else Stores.ROS2_HUMBLE)
    t = d["t"]
    q = quat_zyx(0.0, 0.0, d["eta"][:, 3])
    cmd = [(tk, m.twist([u[0], u[1], u[2]], [0, 0, u[3]])) for tk, u in zip(t, d["mu_ref"])]
    streams = {CMD: ("geometry_msgs/msg/Twist", cmd)}
    if commands_stamped:
        streams = {CMD: ("geometry_msgs/msg/TwistStamped",
                         [(tk + 0.003, m.twist_stamped(tk, [u[0], u[1], u[2]], [0, 0, u[3]]))
                          for tk, u in zip(t, d["mu_ref"])])}
    if layout == "odometry":                  # body twist (FLU); receive times lag the stamps
        streams[ODOM] = ("nav_msgs/msg/Odometry",
                         [(tk + 0.01, m.odom(tk, e[:3], qk, mu[:3], [0, 0, mu[3]]))
                          for tk, e, qk, mu in zip(t, d["eta"], q, d["mu"])])
    else:                                     # PoseStamped + world-frame TwistStamped
        streams[POSE] = ("geometry_msgs/msg/PoseStamped",
                         [(tk + 0.01, m.pose_stamped(tk, e[:3], qk))
                          for tk, e, qk in zip(t, d["eta"], q)])
        streams[VEL] = ("geometry_msgs/msg/TwistStamped",
                        [(tk + 0.02, m.twist_stamped(tk, v[:3], [0, 0, v[3]]))
                         for tk, v in zip(t, d["v_world"])])
    return streams


@pytest.fixture(scope="module")
def flight():
    return synthetic_flight(20.0, 30.0, seed=5, jitter=0.2)


def csv_twin(tmp_path, d):
    p = tmp_path / "twin.csv"
    to_csv_frame(d).to_csv(p, index=False, float_format="%.17g")
    return read_log(p)


def assert_same(log, twin):
    np.testing.assert_allclose(log.t, twin.t, atol=2e-9)      # stamps hold nanoseconds
    for a in ("eta", "mu", "mu_ref"):
        np.testing.assert_allclose(getattr(log, a), getattr(twin, a), atol=1e-6, rtol=0)


@pytest.mark.parametrize("ros", [1, 2])
def test_odometry_bag_reads_as_its_csv_twin(tmp_path, flight, ros):
    name = "flight.bag" if ros == 1 else "flight_bag"
    bag = write_bag(tmp_path / name, ros, flight_streams(flight, ros))
    log = read_log(bag, topics=TOPICS)
    assert_same(log, csv_twin(tmp_path, flight))
    assert log.source == str(bag)


@pytest.mark.parametrize("ros", [1, 2])
def test_pose_and_world_velocity_bag_reads_as_its_csv_twin(tmp_path, flight, ros):
    name = "flight.bag" if ros == 1 else "flight_bag"
    bag = write_bag(tmp_path / name, ros, flight_streams(flight, ros, layout="pose",
                                                         commands_stamped=True))
    log = read_log(bag, topics={"commands": CMD, "pose": POSE, "velocity": VEL})
    assert_same(log, csv_twin(tmp_path, flight))


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_ros2_storage_file_and_format_key(tmp_path, flight, storage):
    bag = write_bag(tmp_path / "b2", 2, flight_streams(flight, 2), storage=storage)
    file = next(bag.glob("*.db3" if storage == "sqlite3" else "*.mcap"))
    log = read_log(file, topics={"commands": CMD.lstrip("/"), "odometry": ODOM})
    assert_same(log, csv_twin(tmp_path, flight))
    assert_same(read_log(bag, "rosbag", topics=TOPICS), csv_twin(tmp_path, flight))


def test_state_resampled_onto_command_times(tmp_path, flight):
    """State at its own stamps, commands at others: linear interpolation onto the commands."""
    m = Msgs(Stores.ROS2_HUMBLE)
    t = flight["t"]
    tc = t[5:-5] + 0.013                           # commands between state samples
    q = quat_zyx(0.0, 0.0, flight["eta"][:, 3])
    streams = {CMD: ("geometry_msgs/msg/Twist", [(tk, m.twist([1.0, 0, 0], [0, 0, 0.2]))
                                                 for tk in tc]),
               ODOM: ("nav_msgs/msg/Odometry",
                      [(tk, m.odom(tk, e[:3], qk, mu[:3], [0, 0, mu[3]]))
                       for tk, e, qk, mu in zip(t, flight["eta"], q, flight["mu"])])}
    log = read_log(write_bag(tmp_path / "r", 2, streams), topics=TOPICS)
    np.testing.assert_allclose(log.t, tc - tc[0], atol=2e-9)
    np.testing.assert_allclose(log.eta[:, 0], np.interp(tc, t, flight["eta"][:, 0]), atol=1e-9)
    np.testing.assert_allclose(log.mu_ref[:, 0], 1.0)


def test_tilted_body_twist_rotated_and_euler_yaw_rate():
    """Hand values: a pure pitch of 90 deg turns body forward into world down; eq. R1."""
    q = quat_zyx(np.array([0.0]), np.array([np.pi / 2 - 1e-12]), np.array([0.0]))
    np.testing.assert_allclose(rotation(q)[0] @ [1.0, 0, 0], [0, 0, -1.0], atol=1e-9)
    # Euler rates (phi_dot, theta_dot, psi_dot) -> body rates, then back to psi_dot
    phi, theta, psi = 0.3, -0.2, 1.1
    e_dot = np.array([0.4, -0.5, 0.7])
    W = np.array([[1, 0, -np.sin(theta)],
                  [0, np.cos(phi), np.sin(phi) * np.cos(theta)],
                  [0, -np.sin(phi), np.cos(phi) * np.cos(theta)]])
    qq = quat_zyx(np.array([phi]), np.array([theta]), np.array([psi]))
    np.testing.assert_allclose(euler_yaw_rate(qq, (W @ e_dot)[None]), [0.7], atol=1e-12)
    np.testing.assert_allclose(yaw(qq), [psi], atol=1e-12)


def test_slerp_through_a_sign_flip_gives_the_yaw_between():
    """q and -q are one orientation: between yaw 30 deg and -(yaw 40 deg) the orientation at
    the midpoint has yaw 35 deg; component-wise interpolation gives about -145 deg."""
    q = quat_zyx(np.zeros(2), np.zeros(2), np.radians([30.0, 40.0]))
    q[1] *= -1
    mid = slerp(np.array([0.5]), np.array([0.0, 1.0]), q)
    np.testing.assert_allclose(np.linalg.norm(mid), 1.0, atol=1e-15)
    got = np.degrees(yaw(mid))[0]
    naive = q.mean(axis=0)
    naive_yaw = np.degrees(yaw((naive / np.linalg.norm(naive))[None]))[0]
    print(f"yaw at the midpoint: Slerp {got:.6f} deg, component-wise {naive_yaw:.3f} deg")
    assert got == pytest.approx(35.0, abs=1e-9)
    assert naive_yaw == pytest.approx(-145.0, abs=1.0)     # what the reader used to give
    ends = slerp(np.array([-1.0, 0.0, 1.0, 2.0]), np.array([0.0, 1.0]), q)
    np.testing.assert_allclose(np.degrees(yaw(ends)), [30, 30, 40, 40], atol=1e-9)


def test_odometry_with_flipping_quaternion_signs_reads_the_body_velocity(tmp_path):
    """A pose whose quaternion changes sign every sample, commands between the samples: the
    body twist comes back as it was sent (it is rotated to the world with the interpolated
    attitude and back with the yaw), the yaw rate as the body yaw rate."""
    m = Msgs(Stores.ROS2_HUMBLE)
    t = np.arange(60) * 0.1
    psi = 2.8 + 0.3 * t                                   # through +-pi as well
    q = quat_zyx(np.zeros_like(t), np.zeros_like(t), psi) * np.where(np.arange(60) % 2, -1,
                                                                     1)[:, None]
    lin, r = np.array([1.0, 0.2, -0.1]), 0.3
    pos = np.column_stack([(lin[0] * np.sin(psi) + lin[1] * np.cos(psi)) / r,   # int R(psi) lin
                           (lin[1] * np.sin(psi) - lin[0] * np.cos(psi)) / r, 1.0 + lin[2] * t])
    tc = t[:-1] + 0.05
    streams = {CMD: ("geometry_msgs/msg/Twist", [(tk, m.twist([0.5, 0, 0], [0, 0, 0]))
                                                 for tk in tc]),
               ODOM: ("nav_msgs/msg/Odometry",
                      [(tk, m.odom(tk, pk, qk, lin, [0, 0, r]))
                       for tk, pk, qk in zip(t, pos, q)])}
    log = read_log(write_bag(tmp_path / "flip", 2, streams), topics=TOPICS)
    np.testing.assert_allclose(log.eta[:, 3], 2.8 + 0.3 * tc, atol=1e-9)
    np.testing.assert_allclose(log.mu, np.tile([*lin, r], (tc.shape[0], 1)), atol=1e-9)


def test_world_frame_commands_rotated_by_yaw(tmp_path, flight):
    m = Msgs(Stores.ROS2_HUMBLE)
    t = flight["t"]
    psi = flight["eta"][:, 3]
    q = quat_zyx(0.0, 0.0, psi)
    streams = {CMD: ("geometry_msgs/msg/Twist", [(tk, m.twist([1.0, 0, 0], [0, 0, 0]))
                                                 for tk in t]),
               ODOM: ("nav_msgs/msg/Odometry",
                      [(tk, m.odom(tk, e[:3], qk, mu[:3], [0, 0, mu[3]]))
                       for tk, e, qk, mu in zip(t, flight["eta"], q, flight["mu"])])}
    log = read_log(write_bag(tmp_path / "w", 2, streams),
                   topics={"commands": {"topic": CMD, "frame": "world"}, "odometry": ODOM})
    psi_u = np.unwrap(psi)
    np.testing.assert_allclose(log.mu_ref[:, :2],
                               np.column_stack([np.cos(psi_u), -np.sin(psi_u)]), atol=1e-9)


# ---- bad input: one LogError naming the file and the topic ----

def _bad(tmp_path, flight, mutate, topics=TOPICS):
    streams = flight_streams(flight, 2)
    mutate(streams)
    bag = write_bag(tmp_path / "bad", 2, streams)
    with pytest.raises(LogError) as exc:
        read_log(bag, topics=topics)
    msg = str(exc.value)
    assert str(bag) in msg and "\n" not in msg
    return msg


def test_missing_topic(tmp_path, flight):
    msg = _bad(tmp_path, flight, lambda s: s.pop(ODOM))
    assert f"topic {ODOM} is not in the bag" in msg


def test_wrong_message_type(tmp_path, flight):
    msg = _bad(tmp_path, flight, lambda s: s.update({ODOM: s[CMD]}))
    assert f"topic {ODOM} has message type geometry_msgs/msg/Twist but should be " \
           "nav_msgs/msg/Odometry" in msg


def test_empty_topic(tmp_path, flight):
    msg = _bad(tmp_path, flight, lambda s: s.update({CMD: (s[CMD][0], [])}))
    assert f"commands: topic {CMD} has no messages" in msg


def test_non_increasing_stamps(tmp_path, flight):
    def mutate(s):
        msgtype, items = s[ODOM]
        items[7] = (items[7][0], items[5][1])     # message 7 carries message 5's stamp
        s[ODOM] = (msgtype, items)
    msg = _bad(tmp_path, flight, mutate)
    assert f"odometry: topic {ODOM} has non-increasing stamps: message 7" in msg


def test_missing_roles_and_unknown_role(tmp_path, flight):
    bag = write_bag(tmp_path / "ok", 2, flight_streams(flight, 2))
    with pytest.raises(LogError, match=r"needs 'odometry' \(nav_msgs/Odometry\) or both 'pose'"):
        read_log(bag, topics={"commands": CMD, "pose": POSE})
    with pytest.raises(LogError, match=r"has unknown role 'imu'"):
        read_log(bag, topics={**TOPICS, "imu": "/imu"})
    with pytest.raises(LogError, match=r"has no 'commands' topic"):
        read_log(bag, topics={"odometry": ODOM})


def _stamp_back(s):
    msgtype, items = s[ODOM]
    items[7] = (items[7][0], items[5][1])
    s[ODOM] = (msgtype, items)


@pytest.mark.parametrize("mutate, topics, expected", [
    (lambda s: None, {"odometry": "/mavros/nope"}, "/mavros/nope is not in the bag"),
    (lambda s: s.update({ODOM: s[CMD]}), {}, "has message type geometry_msgs/msg/Twist"),
    (lambda s: s.update({CMD: (s[CMD][0], [])}), {}, f"topic {CMD} has no messages"),
    (_stamp_back, {}, f"topic {ODOM} has non-increasing stamps"),
], ids=["missing", "wrong-type", "empty", "stamps"])
def test_cli_bad_bag_exit_2_one_line(tmp_path, flight, mutate, topics, expected):
    streams = flight_streams(flight, 1)
    mutate(streams)
    write_bag(tmp_path / "f.bag", 1, streams)
    t = {**TOPICS, **topics}
    (tmp_path / "r.yaml").write_text(
        "name: bag\nidentify:\n  logs: [f.bag]\n"
        f"  topics: {{commands: {t['commands']}, odometry: {t['odometry']}}}\n")
    p = subprocess.run([sys.executable, "-m", "quadsyn.cli", "identify", str(tmp_path / "r.yaml"),
                        "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "f.bag" in lines[0] and expected in lines[0]


@pytest.mark.parametrize("ros", [1, 2])
def test_identify_from_bag_recipe(tmp_path, ros):
    """The stage runs end to end on a bag with the topics given per log entry."""
    d = synthetic_flight(40.0, 30.0, seed=8)
    name = "f.bag" if ros == 1 else "f_ros2"
    write_bag(tmp_path / name, ros, flight_streams(d, ros))
    (tmp_path / "r.yaml").write_text(
        f"name: bag\nidentify:\n  logs:\n    - path: {name}\n"
        f"      topics: {{commands: {CMD}, odometry: {ODOM}}}\n  holdout: 0.25\n")
    p = subprocess.run([sys.executable, "-m", "quadsyn.cli", "identify", str(tmp_path / "r.yaml"),
                        "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    import yaml
    model = yaml.safe_load((tmp_path / "out" / "model.yaml").read_text())
    np.testing.assert_allclose([model["delay_s"][a] for a in ("u_l", "u_m", "u_n", "omega")],
                               d["model"].delay_s, atol=0.02)
    sha = model["sources"][0]["sha256"]            # a ROS 2 folder is hashed file by file
    assert isinstance(sha, str) and len(sha) == 64
