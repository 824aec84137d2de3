"""quadsyn inspect on every log of ../shared/data (and the project's CSV and a test bag), MATLAB
v7.3 read as its v5 twin, ULog topic and field remapping, and check looking inside the logs."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.io as sio

sys.path.insert(0, str(Path(__file__).resolve().parent))

from helpers import M100, PX4, ROOT, SHARED, needs_m100, run_cli  # noqa: E402
from mat73 import write_mat73  # noqa: E402

from quadsyn.errors import LogError  # noqa: E402
from quadsyn.logs.inspect import inspect_log, time_stats  # noqa: E402
from quadsyn.logs.matlab import load_mat, read_mat  # noqa: E402
from quadsyn.logs.readers import read_log  # noqa: E402
from quadsyn.synthetic import synthetic_flight  # noqa: E402

MATS = sorted(SHARED.glob("*/*.mat"))


def cli(*args):
    """The CLI in this process (exit code, stdout, stderr): the commands' own start-up cost,
    not a new interpreter's; tests that need the real process use run_cli."""
    from typer.testing import CliRunner

    from quadsyn.cli import app
    r = CliRunner().invoke(app, [str(a) for a in args])
    return r.exit_code, r.stdout, r.stderr
needs_px4 = pytest.mark.skipif(not PX4.is_file(), reason="no PX4 log in ../shared/data")


def _stats_by_hand(t):
    """Median step, largest step and steps above 3x median, computed here independently."""
    dt = np.diff(np.asarray(t, float))
    med = np.median(dt)
    return len(t), t[-1] - t[0], med, dt.max(), int((dt > 3 * med).sum())


def _check_time(st, t):
    n, span, med, mx, gaps = _stats_by_hand(t)
    assert st["samples"] == n
    assert st["duration_s"] == pytest.approx(span, rel=1e-12)
    assert st["median_dt_s"] == pytest.approx(med, rel=1e-12)
    assert st["max_dt_s"] == pytest.approx(mx, rel=1e-12)
    assert st["gaps"] == gaps


def test_time_stats_counts_gaps_on_a_hand_grid():
    t = np.r_[np.arange(0, 1.0, 0.1), 1.5, 1.6, 2.8]      # steps 0.1 x9, 0.6, 0.1, 1.2
    st = time_stats(t)
    assert st["samples"] == 13 and st["median_dt_s"] == pytest.approx(0.1)
    assert st["max_dt_s"] == pytest.approx(1.2) and st["max_dt_at_s"] == pytest.approx(1.6)
    assert st["gaps"] == 2 and st["long_gaps"] == 1               # > 0.3 s; > 1.0 s


def test_inspect_csv_quickstart_log():
    import pandas as pd

    import quadsyn
    path = ROOT / "data" / "quickstart_flight.csv"
    s = quadsyn.inspect_log(str(path))                  # the public API, as the command
    assert s == inspect_log(path)
    df = pd.read_csv(path)
    assert s["kind"] == "CSV" and [c["name"] for c in s["signals"]] == list(df.columns)
    _check_time(s["time"], df["t"].to_numpy())
    found = {n["role"]: n["found"] for n in s["identify"]["needs"]}
    assert found["velocity (world)"] == ["vx", "vy", "vz", "psi_rate"]
    assert s["identify"]["missing"] == [] and s["identify"]["verdict"] == "reads"
    assert s["identify"]["samples"] == len(df)


@needs_m100
@pytest.mark.parametrize("path", MATS, ids=[p.name for p in MATS])
def test_inspect_every_shared_mat(path):
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = sio.loadmat(path)
    s = inspect_log(path)
    names = [k for k in d if not k.startswith("__")]
    assert s["kind"] == "MATLAB v5" and [r["name"] for r in s["signals"]] == names
    for r in s["signals"]:
        if isinstance(d[r["name"]], np.ndarray) and d[r["name"]].dtype.kind in "fiu":
            assert r["shape"] == list(d[r["name"]].shape)
    gone = [k for k in ("h", "hp", "ul_ref", "um_ref", "un_ref", "w_ref") if k not in d]
    m100 = not gone
    if "dt" in d:                                  # measured time: cumsum(dt) (README)
        dt = d["dt"].ravel()
        _check_time(s["time"], np.r_[0.0, np.cumsum(dt[:-1])])
    elif "t" in d:
        _check_time(s["time"], d["t"].ravel())
    if m100:
        assert s["identify"]["verdict"] == "reads" and s["identify"]["missing"] == []
        assert s["identify"]["samples"] == d["ul_ref"].size
    else:
        assert s["identify"]["verdict"] == "refuses"
        assert f"missing variable '{gone[0]}'" in s["identify"]["message"]
        assert s["identify"]["missing"]


@needs_px4
def test_inspect_px4_ulog_names_what_identify_misses():
    from pyulog import ULog
    u = ULog(str(PX4))
    s = inspect_log(PX4)
    rows = {(r["name"], r["instance"]): r for r in s["signals"]}
    assert len(rows) == len(u.data_list) == 70
    lp = u.get_dataset("vehicle_local_position")
    r = rows[("vehicle_local_position", 0)]
    ts = lp.data["timestamp"] * 1e-6
    assert r["messages"] == len(ts) == 636
    n, span, med, mx, gaps = _stats_by_hand(ts)
    assert r["rate_hz"] == pytest.approx(1 / med) and r["max_dt_s"] == pytest.approx(mx)
    assert r["gaps"] == gaps
    assert s["info"]["ver_hw"] == "CUBEPILOT_CUBEORANGE" and s["info"]["dropouts"] == 1
    assert 6.0 < s["duration_s"] < 7.0       # the README's "short hop" (6.5 s of data)
    assert s["identify"]["missing"] == ["commands"]
    assert "trajectory_setpoint" in s["identify"]["message"]
    found = {n["role"]: n["found"] for n in s["identify"]["needs"]}
    assert found["yaw"] == ["vehicle_local_position.heading"]


def test_inspect_ros_bags(tmp_path):
    from test_rosbag import CMD, ODOM, flight_streams, write_bag
    d = synthetic_flight(8.0, 30.0, seed=2)
    for ros, name in ((1, "f.bag"), (2, "f_ros2")):
        write_bag(tmp_path / name, ros, flight_streams(d, ros))
        s = inspect_log(tmp_path / name)
        assert s["kind"] == ("ROS 1 bag" if ros == 1 else "ROS 2 bag")
        rows = {r["name"]: r for r in s["signals"]}
        assert rows[CMD]["type"] == "geometry_msgs/msg/Twist"
        assert rows[ODOM]["type"] == "nav_msgs/msg/Odometry"
        assert rows[CMD]["messages"] == rows[ODOM]["messages"] == len(d["t"])
        assert rows[CMD]["rate_hz"] == pytest.approx(1 / np.median(np.diff(d["t"])), rel=1e-6)
        notes = {n["role"]: n["note"] for n in s["identify"]["needs"]}
        assert notes["commands"] == f"candidates: {CMD}"
        assert notes["odometry"] == f"candidates: {ODOM}"
        assert s["identify"]["verdict"] == "refuses"            # no topics: mapping yet
        assert "has no 'commands' topic" in s["identify"]["message"]
        sug = s["identify"]["suggested"]              # ... but the bag leaves one choice
        assert sug["topics"] == {"commands": CMD, "odometry": ODOM}
        assert sug["verdict"] == "reads" and sug["samples"] == len(d["t"])


def test_inspect_cli_json_and_text_for_each_format(tmp_path):
    from test_rosbag import flight_streams, write_bag
    write_bag(tmp_path / "f.bag", 1, flight_streams(synthetic_flight(8.0, 30.0, seed=2), 1))
    logs = [ROOT / "data" / "quickstart_flight.csv", tmp_path / "f.bag"]
    logs += [p for p in (M100 / "Test2.mat", PX4) if p.is_file()]
    code, out, err = run_cli("inspect", logs[0], "--json")       # the real process once
    assert code == 0 and json.loads(out)["verdict"] == "reads", err
    for log in logs:
        code, out, err = cli("inspect", log, "--json")
        assert code == 0, err
        doc = json.loads(out)
        assert doc["command"] == "inspect" and doc["ok"] and doc["exit_code"] == 0
        assert doc["path"] == str(log) and doc["verdict"] in ("reads", "refuses")
        assert err.splitlines()[0].startswith(f"{log}: ")          # the human page, on stderr
        code, text, _ = cli("inspect", log)
        assert code == 0 and text.splitlines() == doc["lines"]
        assert "identify would read:" in text


def test_inspect_bad_input_exits_2_with_json_error(tmp_path):
    code, out, err = run_cli("inspect", tmp_path / "nope.csv", "--json")
    assert code == 2
    assert err.strip() == f"error: {tmp_path / 'nope.csv'}: no such log file (or ROS 2 bag folder)"
    doc = json.loads(out)
    assert doc == {"command": "inspect", "exit_code": 2, "ok": False, "error": err.strip(),
                   "lines": []}
    code, out, err = cli("inspect", ROOT / "data" / "quickstart_flight.csv", "--format", "xls")
    assert code == 2 and "--format should be one of auto, csv, mat, ulog, rosbag" in err


# -- MATLAB v7.3 ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def test2_v73(tmp_path_factory):
    if not (M100 / "Test2.mat").is_file():
        pytest.skip("real M100 logs not found in ../shared/data")
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = sio.loadmat(M100 / "Test2.mat")
    path = tmp_path_factory.mktemp("v73") / "Test2_v73.mat"
    return path, d, write_mat73(path, d)


def test_v73_file_has_matlab_layout(test2_v73):
    import h5py
    path, _, _ = test2_v73
    head = path.read_bytes()[:128]
    assert head.startswith(b"MATLAB 7.3 MAT-file") and head[124:128] == b"\x00\x02IM"
    with h5py.File(path) as f:
        assert f.userblock_size == 512
        assert f["h"].shape == (1801, 4) and f["h"].attrs["MATLAB_class"] == b"single"


def test_v73_reads_identical_to_v5(test2_v73):
    path, d, names = test2_v73
    assert len(names) == 35                      # every variable but the struct 'None'
    e = load_mat(path)
    for n in names:
        a, b = d[n], e[n]
        if a.dtype.kind == "U":
            assert list(a) == list(b)
        else:
            assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b), n
    for time in ("measured", "nominal"):
        v5, v73 = read_mat(M100 / "Test2.mat", time), read_mat(path, time)
        for f in ("t", "eta", "mu", "mu_ref"):
            assert np.array_equal(getattr(v5, f), getattr(v73, f)), (time, f)
    s = inspect_log(path)
    assert s["kind"] == "MATLAB v7.3 (HDF5)" and s["identify"]["verdict"] == "reads"


def test_v73_mapped_layout_and_refusals(tmp_path):
    import h5py
    d = synthetic_flight(10.0, 30.0, seed=4)
    path = tmp_path / "f.mat"
    write_mat73(path, {"time": d["t"][None, :], "pose": d["eta"].T, "vel": d["mu"].T,
                       "cmd": d["mu_ref"].T, "label": np.array(["flight 1"])})
    with h5py.File(path, "a") as f:                # a complex variable, as MATLAB stores it
        z = np.zeros((3, 1), dtype=[("real", "<f8"), ("imag", "<f8")])
        z["imag"] = 1.0
        f.create_dataset("zc", data=z).attrs["MATLAB_class"] = np.bytes_("double")
        g = f.create_group("st")
        g.attrs["MATLAB_class"] = np.bytes_("struct")
        g.create_dataset("a", data=np.ones((1, 1))).attrs["MATLAB_class"] = np.bytes_("double")
    variables = {"t": "time", "x": "pose[0]", "y": "pose[1]", "z": "pose[2]", "psi": "pose[3]",
                 "u_l": "vel[0]", "u_m": "vel[1]", "u_n": "vel[2]", "omega": "vel[3]",
                 "u_l_ref": "cmd[0]", "u_m_ref": "cmd[1]", "u_n_ref": "cmd[2]",
                 "omega_ref": "cmd[3]"}
    log = read_log(path, variables=variables)
    np.testing.assert_array_equal(log.mu_ref, d["mu_ref"])
    np.testing.assert_allclose(log.t, d["t"] - d["t"][0], rtol=0, atol=1e-12)
    for var, what in (("label", "holds text"), ("zc", "holds complex values"),
                      ("st", "holds a struct")):
        with pytest.raises(LogError, match=rf"f.mat: variable '{var}' {what}"):
            read_log(path, variables={**variables, "t": var})


# -- ULog remapping ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def px4_flight():
    from ulog_bytes import px4_topics
    d = synthetic_flight(20.0, 30.0, seed=5)
    return d, *px4_topics(d)


def _ulog(tmp_path, topics, name="log.ulg"):
    from ulog_bytes import ulog_bytes
    p = tmp_path / name
    p.write_bytes(ulog_bytes(topics))
    return p


def test_ulog_topics_and_fields_remapped_read_as_px4_names(tmp_path, px4_flight):
    d, lp, sp = px4_flight
    plain = read_log(_ulog(tmp_path, [("vehicle_local_position", 0, lp),
                                      ("trajectory_setpoint", 0, sp)], "plain.ulg"))
    lp2 = {("north" if k == "x" else "east" if k == "y" else k): v for k, v in lp.items()}
    sp2 = {("vel_n" if k == "vx" else k): v for k, v in sp.items()}
    path = _ulog(tmp_path, [("estimator_local_position", 0, lp2), ("my_setpoint", 0, sp2),
                            ("trajectory_setpoint", 0, {**sp, "vx": 0 * sp["vx"] + 9.0})])
    topics = {"vehicle_local_position": "estimator_local_position",
              "trajectory_setpoint": "my_setpoint"}
    fields = {"vehicle_local_position": {"x": "north", "y": "east"},
              "trajectory_setpoint": {"vx": "vel_n"}}
    log = read_log(path, topics=topics, fields=fields)
    for f in ("t", "eta", "mu", "mu_ref"):        # the decoy trajectory_setpoint is not read
        np.testing.assert_array_equal(getattr(log, f), getattr(plain, f))
    with pytest.raises(LogError, match=r"identify.fields.trajectory_setpoint.vx names field "
                                       r"'vel_x', which the log's topic has not"):
        read_log(path, topics=topics, fields={"trajectory_setpoint": {"vx": "vel_x"}})
    with pytest.raises(LogError, match=r"identify.topics.vehicle_local_position names topic "
                                       r"lpos, which the log does not have"):
        read_log(path, topics={"vehicle_local_position": "lpos"})


def test_ulog_px4_v114_velocity_array_read_without_mapping(tmp_path, px4_flight):
    d, lp, sp = px4_flight
    plain = read_log(_ulog(tmp_path, [("vehicle_local_position", 0, lp),
                                      ("trajectory_setpoint", 0, sp)], "plain.ulg"))
    new = {"timestamp": sp["timestamp"], "velocity[0]": sp["vx"], "velocity[1]": sp["vy"],
           "velocity[2]": sp["vz"], "yawspeed": sp["yawspeed"]}
    log = read_log(_ulog(tmp_path, [("vehicle_local_position", 0, lp),
                                    ("trajectory_setpoint", 0, new)]))
    np.testing.assert_array_equal(log.mu_ref, plain.mu_ref)


# -- check looks inside the logs -------------------------------------------------------------
def _recipe(tmp_path, text):
    p = tmp_path / "r.yaml"
    p.write_text(text)
    return p


@needs_px4
def test_corrupt_ulog_is_said_once_as_a_warning_and_never_on_stdout(tmp_path):
    """pyulog prints what it finds wrong on stdout and reads on: with ``--json`` stdout must
    stay one JSON document, and the corruption is one warning on stderr, not silence."""
    raw = bytearray(PX4.read_bytes())
    raw[2007] = 0xFF                      # a data header byte: pyulog resyncs past it
    bad = tmp_path / "bad.ulg"
    bad.write_bytes(raw)
    code, out, err = run_cli("inspect", bad, "--json")
    assert code == 0
    assert json.loads(out)["path"] == str(bad)          # stdout parses: nothing else on it
    said = [ln for ln in err.splitlines() if "pyulog" in ln]
    assert said == [f"warning: {bad}: pyulog found corrupt bytes and skipped them (File "
                    "corruption detected while reading file data!); the data read may have gaps"]


@needs_px4
def test_check_refuses_px4_recipe_identify_would_refuse(tmp_path):
    r = _recipe(tmp_path, f"name: a\nidentify: {{logs: [{PX4}]}}\n")
    code, out, err = run_cli("check", r)
    assert code == 2 and out == ""
    assert err.strip() == (f"error: {PX4}: identify.logs[0]: identify would refuse this log: "
                           "commands: missing topic trajectory_setpoint or "
                           "vehicle_local_position_setpoint (the velocity setpoints vx, vy, vz, "
                           "yawspeed)")
    code, _, err_id = cli("identify", r, "--out", tmp_path / "o")
    assert code == 2 and "missing topics trajectory_setpoint and " \
        "vehicle_local_position_setpoint" in err_id
    # remapped onto a topic the log has, check passes (identify then reads it)
    ok = _recipe(tmp_path, f"name: a\nidentify:\n  logs:\n    - path: {PX4}\n      topics: "
                           "{trajectory_setpoint: vehicle_attitude_setpoint}\n      fields: "
                           "{trajectory_setpoint: {vx: 'q_d[0]', vy: 'q_d[1]', vz: 'q_d[2]'}}\n")
    code, out, err = cli("check", ok, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["verdict"] == "ok" and doc["logs"] == [str(PX4)]


@pytest.mark.parametrize("mutate,message", [
    (lambda df: df.drop(columns=["z"]), r"position/yaw: missing z"),
    (lambda df: df.drop(columns=["vx", "vy", "vz", "psi_rate"]),
     r"velocity \(world\): missing vx, vy, vz, psi_rate \(needs body u_l"),
    (lambda df: df.drop(columns=["omega_ref"]), r"commands: missing omega_ref"),
])
def test_check_refuses_csv_missing_columns(tmp_path, mutate, message):
    from quadsyn.synthetic import to_csv_frame
    mutate(to_csv_frame(synthetic_flight(10.0, 30.0, seed=1))).to_csv(tmp_path / "l.csv",
                                                                       index=False)
    import re
    code, _, err = cli("check", _recipe(tmp_path, "name: a\nidentify: {logs: [l.csv]}\n"))
    assert code == 2 and re.search(rf"l.csv: identify.logs\[0\]: identify would refuse this "
                                   rf"log: {message}", err), err


def test_check_refuses_bag_with_a_missing_topic(tmp_path):
    from test_rosbag import CMD, flight_streams, write_bag
    write_bag(tmp_path / "f.bag", 1, flight_streams(synthetic_flight(8.0, 30.0, seed=2), 1))
    r = _recipe(tmp_path, "name: a\nidentify:\n  logs:\n    - path: f.bag\n      topics: "
                          f"{{commands: {CMD}, odometry: /odom}}\n")
    code, _, err = cli("check", r)
    assert code == 2
    assert "f.bag: identify.logs[0]: identify would refuse this log: odometry: missing " \
           "odometry (topic /odom is not in the bag)" in err


def test_check_refuses_bag_without_topics_suggesting_them(tmp_path):
    from test_rosbag import CMD, ODOM, flight_streams, write_bag
    write_bag(tmp_path / "f.bag", 1, flight_streams(synthetic_flight(8.0, 30.0, seed=2), 1))
    code, _, err = cli("check", _recipe(tmp_path, "name: a\nidentify: {logs: [f.bag]}\n"))
    assert code == 2
    assert err.strip().endswith(
        "f.bag: identify.logs[0]: identify would refuse this log: topics mapping: missing "
        "topics (a bag needs topics: {commands: ..., odometry: ...} (or pose and velocity); "
        f"e.g. topics: {{commands: {CMD}, odometry: {ODOM}}})")


def test_one_topics_mapping_serves_bags_and_ulogs(tmp_path, px4_flight):
    """identify.topics holds ROS roles and ULog topics at once: each log takes its own keys;
    on a log's own entry a key of the other format is refused."""
    from test_rosbag import CMD, ODOM, flight_streams, write_bag

    from quadsyn.logs.readers import read_entry
    from quadsyn.recipe import load_recipe
    d, lp, sp = px4_flight
    write_bag(tmp_path / "f.bag", 1, flight_streams(synthetic_flight(8.0, 30.0, seed=2), 1))
    _ulog(tmp_path, [("vehicle_local_position", 0, lp), ("my_sp", 0, sp)])
    r = _recipe(tmp_path, "name: a\nidentify:\n  logs: [f.bag, log.ulg]\n  topics: {commands: "
                          f"{CMD}, odometry: {ODOM}, trajectory_setpoint: my_sp}}\n")
    rec = load_recipe(r)
    bag, ulg = (read_entry(e) for e in rec.identify.log_entries)
    assert bag.n == 240 and ulg.n == len(d["t"])
    code, _, err = cli("check", r)
    assert code == 0, err
    r = _recipe(tmp_path, "name: a\nidentify:\n  logs:\n    - path: log.ulg\n      topics: "
                          f"{{commands: {CMD}}}\n")
    with pytest.raises(LogError, match=r"log.ulg: identify.logs\[0\].topics.commands does not "
                                       r"apply to this ulog log: its topics map ULog topics"):
        read_entry(load_recipe(r).identify.log_entries[0])
