import numpy as np
import pytest
from helpers import M100, PX4, needs_m100

from quadsyn.errors import LogError
from quadsyn.logs.flightlog import DataWarning, make_flight_log, world_to_body
from quadsyn.logs.readers import flight_log_from_ulog, read_log
from quadsyn.synthetic import synthetic_flight, to_csv_frame


@pytest.fixture
def csv_log(tmp_path):
    d = synthetic_flight(20.0, 30.0, seed=3)
    df = to_csv_frame(d)
    return tmp_path, df, d


def write(tmp_path, df, name="log.csv"):
    p = tmp_path / name
    df.to_csv(p, index=False)
    return p


def test_csv_world_velocity_rotated_with_same_sample_yaw(csv_log):
    tmp, df, d = csv_log
    log = read_log(write(tmp, df))
    np.testing.assert_allclose(log.mu, d["mu"], atol=1e-9)
    np.testing.assert_allclose(log.t, d["t"])


def test_world_to_body_hand_value():
    # psi = 90 deg: world +x is body -u_m
    mu = world_to_body(np.array([np.pi / 2]), np.array([[1.0, 0.0, 0.5, 0.1]]))
    np.testing.assert_allclose(mu, [[0.0, -1.0, 0.5, 0.1]], atol=1e-12)


def test_csv_columns_mapping(csv_log):
    tmp, df, _ = csv_log
    p = write(tmp, df.rename(columns={"t": "time_s", "u_l_ref": "cmd_fwd"}))
    log = read_log(p, columns={"t": "time_s", "u_l_ref": "cmd_fwd"})
    assert log.n == len(df)
    with pytest.raises(LogError, match=r"missing column 't'"):
        read_log(p)
    with pytest.raises(LogError, match=r"identify.columns.t names column 'nope'"):
        read_log(p, columns={"t": "nope"})


def test_nan_rows_dropped_with_warning(csv_log):
    tmp, df, _ = csv_log
    df.loc[[10, 11, 40], "vx"] = np.nan
    with pytest.warns(DataWarning, match=r"dropped 3 sample\(s\) with NaN or inf values "
                                         r"\(first at index 10\)"):
        log = read_log(write(tmp, df))
    assert log.n == len(df) - 3


def test_too_many_nan_rows_refused(csv_log):
    tmp, df, _ = csv_log
    df.loc[: len(df) // 2, "x"] = np.inf
    with pytest.raises(LogError, match=r"samples hold NaN or inf values"):
        read_log(write(tmp, df))


def test_duplicated_timestamps_dropped_with_warning(csv_log):
    tmp, df, _ = csv_log
    df.loc[5, "t"] = df.loc[4, "t"]
    with pytest.warns(DataWarning, match=r"dropped 1 sample\(s\) with a duplicated timestamp"):
        log = read_log(write(tmp, df))
    assert log.n == len(df) - 1 and np.all(np.diff(log.t) > 0)


def test_decreasing_time_refused(csv_log):
    tmp, df, _ = csv_log
    df.loc[7, "t"] = df.loc[5, "t"] - 0.01
    with pytest.raises(LogError, match=r"time is not increasing: t\[7\]"):
        read_log(write(tmp, df))


def test_long_gap_refused_short_gap_warned(csv_log):
    tmp, df, _ = csv_log
    g = df.copy()
    g.loc[300:, "t"] += 0.15                  # ~5 median steps: kept, with a warning
    with pytest.warns(DataWarning, match=r"1 step\(s\) longer than 3 median steps"):
        log = read_log(write(tmp, g))
    assert log.n == len(df)
    g = df.copy()
    g.loc[300:, "t"] += 2.0
    with pytest.raises(LogError, match=r"gap of 2.03 s .* split the log there"):
        read_log(write(tmp, g))


def test_too_short_refused(csv_log):
    tmp, df, _ = csv_log
    with pytest.raises(LogError, match=r"too short to fit: 30 samples"):
        read_log(write(tmp, df.iloc[:30]))


def test_non_numeric_and_unreadable(tmp_path, csv_log):
    _, df, _ = csv_log
    df = df.astype({"x": object})
    df.loc[3, "x"] = "oops"
    with pytest.raises(LogError, match=r"column 'x' holds non-numeric values"):
        read_log(write(tmp_path, df))
    p = tmp_path / "junk.mat"
    p.write_bytes(b"\x00\x01 not a mat file")
    with pytest.raises(LogError, match=r"junk.mat: not a readable MATLAB file"):
        read_log(p)
    with pytest.raises(LogError, match=r"no such log file"):
        read_log(tmp_path / "missing.csv")
    with pytest.raises(LogError, match=r"cannot tell the format from suffix '.txt'"):
        (tmp_path / "a.txt").write_text("t\n1\n")
        read_log(tmp_path / "a.txt")


def test_missing_velocity_columns(tmp_path, csv_log):
    _, df, _ = csv_log
    with pytest.raises(LogError, match=r"missing velocity columns"):
        read_log(write(tmp_path, df.drop(columns=["vx"])))


@needs_m100
def test_m100_mat_measured_and_nominal_time():
    log = read_log(M100 / "Test2.mat")
    nominal = read_log(M100 / "Test2.mat", time="nominal")
    assert log.n == nominal.n == 1801
    assert nominal.duration == pytest.approx(60.0)
    # measured time is cumsum(dt), about 5 % longer than the nominal grid
    assert 1.03 < log.duration / nominal.duration < 1.08
    # body velocities recomputed with the same sample's yaw reproduce the log's hp
    import warnings

    import scipy.io as sio
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = sio.loadmat(M100 / "Test2.mat")
    hp = d["hp"].astype(float)
    psi = d["h"][3].astype(float)
    np.testing.assert_allclose(log.mu[:, 0], np.cos(psi) * hp[0] + np.sin(psi) * hp[1], atol=1e-6)


@needs_m100
def test_mat_missing_variable(tmp_path):
    import scipy.io as sio
    sio.savemat(tmp_path / "bad.mat", {"h": np.zeros((4, 100)), "hp": np.zeros((4, 100))})
    with pytest.raises(LogError, match=r"bad.mat: missing variable 'ul_ref'"):
        read_log(tmp_path / "bad.mat")


@pytest.mark.skipif(not PX4.is_file(), reason="PX4 sample log not found")
def test_real_ulog_without_setpoints_names_missing_topics():
    with pytest.raises(LogError, match=r"missing topics trajectory_setpoint and "
                                       r"vehicle_local_position_setpoint"):
        read_log(PX4)


def test_ulog_conversion_ned_to_enu_and_body_frame():
    n = 400
    t_us = np.arange(n) * 20000                       # 50 Hz
    heading = np.full(n, 0.0)                          # NED yaw 0: facing north = ENU +y
    lp = {"timestamp": t_us, "x": np.linspace(0, 4, n), "y": np.zeros(n), "z": np.full(n, -2.0),
          "vx": np.full(n, 0.5), "vy": np.zeros(n), "vz": np.zeros(n), "heading": heading}
    sp = {"timestamp": t_us[::5], "vx": np.full(n // 5, 0.6), "vy": np.zeros(n // 5),
          "vz": np.full(n // 5, -0.1), "yawspeed": np.zeros(n // 5)}
    log = flight_log_from_ulog("fake.ulg",
                               {"vehicle_local_position": lp, "trajectory_setpoint": sp})
    np.testing.assert_allclose(log.eta[:, 2], 2.0)             # z up
    np.testing.assert_allclose(log.eta[:, 3], np.pi / 2)        # ENU yaw of north
    np.testing.assert_allclose(log.eta[-1, 1], 4.0)             # north -> ENU y
    np.testing.assert_allclose(log.mu[:, 0], 0.5, atol=1e-9)    # flying forward
    np.testing.assert_allclose(log.mu_ref[:, 0], 0.6, atol=1e-9)
    np.testing.assert_allclose(log.mu_ref[:, 2], 0.1, atol=1e-9)  # climb command


def test_make_flight_log_requires_one_velocity():
    t = np.arange(100) * 0.1
    z = np.zeros((100, 4))
    with pytest.raises(LogError, match="needs measured velocity"):
        make_flight_log("x", t, z, z)
    with pytest.raises(LogError, match=r"has shape \(100, 3\) but should be \(100, 4\)"):
        make_flight_log("x", t, z[:, :3], z, mu=z)


# -- ULog topic instances (multi_id) and duplicated timestamps ---------------------------------
LP, SP = "vehicle_local_position", "trajectory_setpoint"


@pytest.fixture(scope="module")
def px4_flight():
    """A synthetic flight as PX4 topics, and a second estimate of it: 3 m further north-east
    and its velocities 10 % larger (what a second estimator instance might log)."""
    from ulog_bytes import px4_topics
    lp, sp = px4_topics(synthetic_flight(20.0, 30.0, seed=5))
    other = {**lp, "x": lp["x"] + 3.0, "y": lp["y"] + 3.0,
             **{k: 1.1 * lp[k] for k in ("vx", "vy", "vz")}}
    return lp, other, sp


def write_ulog(tmp_path, topics, name="log.ulg"):
    from ulog_bytes import ulog_bytes
    p = tmp_path / name
    p.write_bytes(ulog_bytes(topics))
    return p


def test_ulog_with_two_instances_of_a_needed_topic_is_refused_naming_them(tmp_path, px4_flight):
    lp, other, sp = px4_flight
    path = write_ulog(tmp_path, [(LP, 0, lp), (LP, 1, other), (SP, 0, sp)])
    with pytest.raises(LogError, match=rf"log.ulg: topic {LP} has instances 0, 1 \(multi_id\) "
                                       r"and quadsyn will not guess which one to fit on: choose "
                                       rf"one with identify\.instances: \{{{LP}: 0\}}$"):
        read_log(path)
    two = write_ulog(tmp_path, [(LP, 0, lp), (SP, 0, sp), (SP, 1, sp)], "sp.ulg")
    with pytest.raises(LogError, match=rf"topic {SP} has instances 0, 1"):
        read_log(two, instances={LP: 0})


@pytest.mark.parametrize("chosen", [0, 1])
def test_ulog_instance_chosen_is_the_one_read(tmp_path, px4_flight, chosen):
    lp, other, sp = px4_flight
    both = write_ulog(tmp_path, [(LP, 0, lp), (LP, 1, other), (SP, 0, sp)])
    log = read_log(both, instances={LP: chosen})
    # second method: a log that holds only the chosen instance (as multi_id 0)
    alone = read_log(write_ulog(tmp_path, [(LP, 0, (lp, other)[chosen]), (SP, 0, sp)], "a.ulg"))
    for field in ("t", "eta", "mu", "mu_ref"):
        np.testing.assert_array_equal(getattr(log, field), getattr(alone, field))
    # and by hand: ENU x = NED y, whose first sample is 3 m further in instance 1
    assert log.eta[0, 0] == pytest.approx(float(np.float32(lp["y"][0])) + 3.0 * chosen, abs=1e-5)
    assert f"{LP} instance {chosen}" in log.notes


def test_ulog_instance_that_is_not_in_the_log_names_the_ones_there(tmp_path, px4_flight):
    lp, other, sp = px4_flight
    path = write_ulog(tmp_path, [(LP, 0, lp), (LP, 1, other), (SP, 0, sp)])
    with pytest.raises(LogError, match=rf"identify\.instances\.{LP} is 2 but the log has "
                                       rf"instance\(s\) 0, 1 of {LP}"):
        read_log(path, instances={LP: 2})
    with pytest.raises(LogError, match=r"identify\.instances\.vehicle_attitude is 0 but the log "
                                       r"has no topic vehicle_attitude"):
        read_log(path, instances={LP: 0, "vehicle_attitude": 0})


def test_ulog_instances_of_a_topic_not_read_are_ignored(tmp_path, px4_flight):
    """vehicle_local_position carries the heading, so vehicle_attitude is not read."""
    lp, _, sp = px4_flight
    n = lp["timestamp"].shape[0]
    att = {"timestamp": lp["timestamp"], **{f"q[{i}]": np.full(n, float(i == 0))
                                             for i in range(4)}}
    path = write_ulog(tmp_path, [(LP, 0, lp), (SP, 0, sp), ("vehicle_attitude", 0, att),
                                 ("vehicle_attitude", 1, att)])
    assert read_log(path).n == n
    no_heading = {k: v for k, v in lp.items() if k != "heading"}
    path = write_ulog(tmp_path, [(LP, 0, no_heading), (SP, 0, sp), ("vehicle_attitude", 0, att),
                                 ("vehicle_attitude", 1, att)], "att.ulg")
    with pytest.raises(LogError, match=r"topic vehicle_attitude has instances 0, 1"):
        read_log(path)
    log = read_log(path, instances={"vehicle_attitude": 1})
    np.testing.assert_allclose(log.eta[:, 3], np.pi / 2)        # q = 1: NED yaw 0 = ENU pi/2


def test_instances_apply_to_ulog_only(tmp_path, csv_log):
    d, df, _ = csv_log
    with pytest.raises(LogError, match=r"identify\.instances applies to PX4 ULog files only"):
        read_log(write(d, df), instances={LP: 0})


def test_ulog_duplicated_timestamps_are_reported_as_such_not_as_nan(tmp_path, px4_flight):
    """Every state sample logged twice (the issue's "1800 of 1800 samples hold NaN"): the yaw
    rate differentiated over zero steps used to be NaN everywhere."""
    import warnings
    lp, _, sp = px4_flight
    n = lp["timestamp"].shape[0]
    twice = {k: np.repeat(v, 2) for k, v in lp.items()}
    path = write_ulog(tmp_path, [(LP, 0, twice), (SP, 0, sp)])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = read_log(path)
    messages = [str(w.message) for w in caught if issubclass(w.category, DataWarning)]
    assert messages == [f"{path}: dropped {n} sample(s) with a duplicated timestamp (first at "
                        f"t = {lp['timestamp'][0] * 1e-6:.6g} s), keeping the first of each"]
    assert log.n == n and np.all(np.isfinite(log.mu))
    np.testing.assert_array_equal(log.eta, read_log(write_ulog(
        tmp_path, [(LP, 0, lp), (SP, 0, sp)], "once.ulg")).eta)


def _ulog_topics(n=400, heading=True):
    """A PX4 flight yawing at a constant 0.2 rad/s (NED), 50 Hz, as pyulog gives its topics."""
    t_us = np.arange(n) * 20000
    yaw = 0.2 * t_us * 1e-6
    lp = {"timestamp": t_us, "x": np.linspace(0, 4, n), "y": np.zeros(n), "z": np.full(n, -2.0),
          "vx": np.full(n, 0.5), "vy": np.zeros(n), "vz": np.zeros(n)}
    if heading:
        lp["heading"] = yaw
    att = {"timestamp": t_us, "q[0]": np.cos(yaw / 2), "q[1]": np.zeros(n),
           "q[2]": np.zeros(n), "q[3]": np.sin(yaw / 2)}
    sp = {"timestamp": t_us[::5], "vx": np.full(n // 5, 0.6), "vy": np.zeros(n // 5),
          "vz": np.zeros(n // 5), "yawspeed": np.full(n // 5, 0.2)}
    return {"vehicle_local_position": lp, "vehicle_attitude": att, "trajectory_setpoint": sp}


@pytest.mark.parametrize("topic,field,message", [
    ("vehicle_local_position", "x", r"topic vehicle_local_position has no field x \(needs "
                                    r"timestamp, x, y, z, vx, vy, vz\)"),
    ("vehicle_local_position", "vz", r"vehicle_local_position has no field vz"),
    ("vehicle_attitude", "q[3]", r"vehicle_attitude has no field q\[3\]"),
    ("trajectory_setpoint", "timestamp", r"trajectory_setpoint has no field timestamp"),
])
def test_ulog_missing_fields_name_topic_and_field(topic, field, message):
    topics = _ulog_topics(heading=False)
    del topics[topic][field]
    with pytest.raises(LogError, match=message):
        flight_log_from_ulog("fake.ulg", topics)


def test_ulog_duplicated_timestamps_dropped_and_yaw_rate_kept():
    """Every stamp twice (issue 14: reported as '1800 of 1800 samples hold NaN'): the
    duplicates are dropped with a warning, and the yaw rate is the one of the distinct samples:
    -0.2 rad/s in ENU (psi = pi/2 - yaw_ned)."""
    topics = _ulog_topics()
    lp = topics["vehicle_local_position"]
    topics["vehicle_local_position"] = {k: np.repeat(v, 2) for k, v in lp.items()}
    with pytest.warns(DataWarning, match=r"dropped 400 sample\(s\) with a duplicated timestamp"):
        log = flight_log_from_ulog("fake.ulg", topics)
    assert log.n == 400
    np.testing.assert_allclose(log.mu[:, 3], -0.2, atol=1e-9)


def test_nominal_time_refused_for_csv(csv_log):
    tmp, df, _ = csv_log
    with pytest.raises(LogError, match=r"identify.time is nominal, but a csv log has only "
                                       r"measured time stamps"):
        read_log(write(tmp, df), time="nominal")


def test_folder_and_special_file_are_named_as_such(tmp_path):
    (tmp_path / "flight.csv").mkdir()
    with pytest.raises(LogError, match=r"flight.csv: is a folder, not a log file"):
        read_log(tmp_path / "flight.csv")
    with pytest.raises(LogError, match=r"/dev/null: is not a regular file"):
        read_log("/dev/null")
    with pytest.raises(LogError, match=r"no such log file"):
        read_log(tmp_path / "absent.csv")


# -- ULog yaw rate: the gyro's body rates where the log has them ------------------------------
def _tilted_yawing_topics(noise=0.0, n=500, seed=0):
    """A PX4 flight rolling, pitching and yawing (NED Euler angles known in closed form), its
    heading at 50 Hz with white noise of ``noise`` rad, vehicle_angular_velocity at 250 Hz as
    the body rates of those Euler rates: (p, q, r) = W(phi, theta) (phi', theta', psi')."""
    def euler(t):
        return (0.25 * np.sin(1.3 * t), 0.15 * np.cos(0.7 * t), 0.4 * t + 0.5 * np.sin(0.9 * t))

    def euler_rate(t):
        return (0.325 * np.cos(1.3 * t), -0.105 * np.sin(0.7 * t), 0.4 + 0.45 * np.cos(0.9 * t))

    def quat(t):
        phi, th, psi = euler(t)
        cr, sr, cp, sp, cy, sy = (f(a / 2) for a in (phi, th, psi) for f in (np.cos, np.sin))
        return {"q[0]": cr * cp * cy + sr * sp * sy, "q[1]": sr * cp * cy - cr * sp * sy,
                "q[2]": cr * sp * cy + sr * cp * sy, "q[3]": cr * cp * sy - sr * sp * cy}
    topics = _ulog_topics(n)
    t = topics["vehicle_local_position"]["timestamp"] * 1e-6
    rng = np.random.default_rng(seed)
    topics["vehicle_local_position"]["heading"] = euler(t)[2] + noise * rng.standard_normal(n)
    ta_us = np.arange(0, n * 20000, 7000)                   # attitude on its own stamps
    topics["vehicle_attitude"] = {"timestamp": ta_us, **quat(ta_us * 1e-6)}
    tr_us = np.arange(0, n * 20000, 4000) + 1500            # rates at 250 Hz, offset
    tr = tr_us * 1e-6
    (phi, th, _), (dphi, dth, dpsi) = euler(tr), euler_rate(tr)
    p = dphi - np.sin(th) * dpsi
    q = np.cos(phi) * dth + np.sin(phi) * np.cos(th) * dpsi
    r = -np.sin(phi) * dth + np.cos(phi) * np.cos(th) * dpsi
    topics["vehicle_angular_velocity"] = {"timestamp": tr_us, "xyz[0]": p, "xyz[1]": q,
                                          "xyz[2]": r}
    return topics, t, -euler_rate(t)[2]                     # ENU yaw rate = -NED yaw rate


def test_ulog_yaw_rate_from_vehicle_angular_velocity():
    """With the gyro in the log the yaw rate is the Euler rate of its body rates (tilted
    flight: r alone would be off by the roll and pitch), not the derivative of a noisy
    heading."""
    topics, t, expected = _tilted_yawing_topics(noise=0.01)
    log = flight_log_from_ulog("fake.ulg", topics)
    inside = (t >= 0.0015) & (t <= t[-1])                   # the rates start 1.5 ms in
    got = log.mu[inside[: log.n], 3]
    err = np.max(np.abs(got - expected[inside]))
    psi = np.pi / 2 - np.unwrap(topics["vehicle_local_position"]["heading"])
    grad_err = np.max(np.abs(np.gradient(psi, t) - expected))
    r_err = np.max(np.abs(np.interp(t, topics["vehicle_angular_velocity"]["timestamp"] * 1e-6,
                                    -topics["vehicle_angular_velocity"]["xyz[2]"]) - expected))
    print(f"ENU yaw rate max error: from the gyro {err:.2e} rad/s, -r alone {r_err:.3f}, "
          f"gradient of the heading {grad_err:.3f}")
    assert err < 1e-5                                      # linear interpolation at 250 Hz
    assert grad_err > 0.3 and r_err > 0.02                 # what it is not
    assert "yaw rate from vehicle_angular_velocity and vehicle_attitude; 1 sample(s) outside " \
           "its time span differentiated from the heading" in log.notes
    assert log.mu[0, 3] == pytest.approx(np.gradient(psi, t)[0])   # before the first rate


def test_ulog_yaw_rate_falls_back_to_the_heading_derivative():
    topics, t, _ = _tilted_yawing_topics(noise=0.01)
    del topics["vehicle_angular_velocity"]
    log = flight_log_from_ulog("fake.ulg", topics)
    psi = np.pi / 2 - np.unwrap(topics["vehicle_local_position"]["heading"])
    np.testing.assert_allclose(log.mu[:, 3], np.gradient(psi, t), rtol=0, atol=1e-12)
    assert ("yaw rate differentiated from the heading (the log has no "
            "vehicle_angular_velocity)") in log.notes
    topics, t, _ = _tilted_yawing_topics()
    del topics["vehicle_angular_velocity"]["xyz[2]"]
    with pytest.raises(LogError, match=r"fake.ulg: topic vehicle_angular_velocity has no field "
                                       r"xyz\[2\] \(needs timestamp, xyz\[0\], xyz\[1\], "
                                       r"xyz\[2\]\)$"):
        flight_log_from_ulog("fake.ulg", topics)


def test_ulog_yaw_rate_through_a_written_ulog(tmp_path):
    """The reader asks pyulog for vehicle_angular_velocity (float32 in the file)."""
    topics, t, expected = _tilted_yawing_topics()
    path = write_ulog(tmp_path, [(name, 0, data) for name, data in topics.items()])
    log = read_log(path)
    assert np.max(np.abs(log.mu[1:, 3] - expected[1:])) < 1e-3    # float32 rates and angles


@pytest.mark.skipif(not PX4.is_file(), reason="PX4 sample log not found")
def test_px4_sample_gyro_yaw_rate_has_the_heading_derivative_sign():
    """The real log: the gyro's yaw rate follows the heading's derivative (a sign or axis
    mistake would anti-correlate). Not equal: there the estimator's heading turns about 2.3
    times what the bias-corrected gyro integrates to."""
    from pyulog import ULog

    from quadsyn.logs.readers import ulog_yaw_rate
    u = ULog(str(PX4), ["vehicle_local_position", "vehicle_attitude",
                        "vehicle_angular_velocity"])
    topics = {d.name: d.data for d in u.data_list}
    lp = topics["vehicle_local_position"]
    t = lp["timestamp"] * 1e-6
    psi = np.pi / 2 - np.unwrap(np.asarray(lp["heading"], float))
    rate, note = ulog_yaw_rate(str(PX4), topics, {}, "identify.instances", t, psi)
    corr = np.corrcoef(rate, np.gradient(psi, t))[0, 1]
    print(f"PX4 sample: correlation of the gyro yaw rate with d heading/dt {corr:.3f}")
    assert note.startswith("yaw rate from vehicle_angular_velocity")
    assert corr > 0.8
