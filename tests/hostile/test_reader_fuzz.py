"""Random corruptions of valid logs through every reader: a FlightLog or a LogError (one line),
never another exception; and the MATLAB encodings a log must not be silently coerced from."""

import numpy as np
import pytest
import scipy.io as sio
from generators import ENCODINGS, MAT_VARIABLES, REFUSED_ENCODINGS, corrupted_csv, damaged, m100_mat
from helpers import PX4
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadsyn.errors import QuadsynError
from quadsyn.logs.readers import read_log
from quadsyn.synthetic import synthetic_flight

FUZZ = settings(max_examples=80, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


def _read_or_refuse(path, **kw):
    try:
        log = read_log(path, **kw)
    except QuadsynError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 600, str(exc)
        return None
    assert np.all(np.isfinite(log.t)) and np.all(np.diff(log.t) > 0)
    return log


@FUZZ
@given(data=st.data())
def test_corrupted_csv(tmp_path, data):
    text, must_refuse = corrupted_csv(data)
    path = tmp_path / "log.csv"
    path.write_text(text)
    log = _read_or_refuse(path)
    assert log is None or not must_refuse, "time not in seconds, or going back, was accepted"


@pytest.mark.parametrize("variable", MAT_VARIABLES)
@pytest.mark.parametrize("encoding", sorted(ENCODINGS))
def test_mat_encodings_are_refused_or_read_faithfully(tmp_path, variable, encoding):
    d = m100_mat()
    d[variable] = ENCODINGS[encoding](d[variable])
    path = tmp_path / "log.mat"
    sio.savemat(path, d)
    log = _read_or_refuse(path)
    # t is not read when dt is there (measured time): only the variables read must be refused
    if encoding in REFUSED_ENCODINGS and variable != "t":
        assert log is None, f"{encoding} {variable} was accepted"


@FUZZ
@given(data=st.data())
def test_corrupted_mat_bytes(tmp_path, data):
    path = tmp_path / "base.mat"
    sio.savemat(path, m100_mat(120))
    bad = tmp_path / "log.mat"
    bad.write_bytes(damaged(path.read_bytes(), data, 20))
    _read_or_refuse(bad)


@pytest.mark.skipif(not PX4.is_file(), reason="no PX4 log in ../shared/data")
@FUZZ
@given(data=st.data())
def test_corrupted_ulog_bytes(tmp_path, data):
    bad = tmp_path / "log.ulg"
    bad.write_bytes(damaged(PX4.read_bytes(), data, 30))
    _read_or_refuse(bad)


@FUZZ
@given(data=st.data())
def test_generated_ulogs_with_instances_duplicates_and_missing_fields(tmp_path, data):
    """ULogs written field by field: topics in 1-3 instances, timestamps repeated, fields left
    out; read with or without a chosen instance. A FlightLog or one clear line, never a crash;
    several instances of the state topic with none chosen are always refused."""
    from ulog_bytes import px4_topics, ulog_bytes
    lp, sp = px4_topics(synthetic_flight(8.0, 30.0, seed=data.draw(st.integers(0, 3))))
    n_lp = data.draw(st.integers(1, 3))
    if data.draw(st.booleans()):                                     # duplicated timestamps
        k = data.draw(st.integers(1, len(lp["timestamp"])))
        idx = np.sort(np.concatenate([np.arange(len(lp["timestamp"])), np.arange(k)]))
        lp = {f: v[idx] for f, v in lp.items()}
    drop = data.draw(st.sampled_from([None, "x", "vz", "heading"]))   # timestamp: always there
    if drop is not None:
        lp = {f: v for f, v in lp.items() if f != drop}
    topics = [("vehicle_local_position", i, lp) for i in range(n_lp)]
    topics += [("trajectory_setpoint", i, sp) for i in range(data.draw(st.integers(0, 2)))]
    path = tmp_path / "gen.ulg"
    path.write_bytes(ulog_bytes(topics))
    chosen = data.draw(st.sampled_from([None, 0, 1, 5]))
    instances = {} if chosen is None else {"vehicle_local_position": chosen}
    log = _read_or_refuse(path, instances=instances)
    if n_lp > 1 and chosen is None:
        assert log is None


def _definition_boundaries(raw: bytes) -> list[int]:
    """Offsets of the messages of a ULog's definitions section (header: 16 bytes; a message:
    uint16 size, uint8 type, payload) and of the first subscription ('A') that ends it."""
    import struct
    p, out = 16, []
    while p + 3 <= len(raw):
        out.append(p)
        size, kind = struct.unpack("<HB", raw[p:p + 3])
        if chr(kind) == "A":
            break
        p += 3 + size
    return out


def _cut_in_a_damaged_header(raw: bytes, at: int, back_to: int) -> bytes:
    """``raw`` cut at message offset ``at``, then a header of type 0 (corrupt, for pyulog)
    whose claimed size sends pyulog's recovery (seek back 2 + size from 13 bytes on) to the
    earlier message offset ``back_to``: it parses its way to ``at`` again, and again."""
    import struct
    return raw[:at] + struct.pack("<HB", at + 11 - back_to, 0) + bytes(10)


def _refused_promptly(path) -> float:
    import time
    start = time.monotonic()
    assert _read_or_refuse(path) is None
    return time.monotonic() - start


@pytest.mark.parametrize("back", [1, 2])
def test_a_ulog_cut_inside_a_damaged_header_is_refused_not_read_for_ever(tmp_path, back):
    """pyulog's recovery seeks back by the size a corrupt header claims; at the end of a file
    that is further back than it read, and it read the same bytes for ever (the fuzz test above
    hung CI so). The read is bounded (quadsyn.logs.ulog_map.READ_BUDGET): one line, at once."""
    from ulog_bytes import px4_topics, ulog_bytes
    lp, sp = px4_topics(synthetic_flight(8.0, 30.0, seed=0))
    raw = ulog_bytes([("vehicle_local_position", 0, lp), ("trajectory_setpoint", 0, sp)])
    cuts = _definition_boundaries(raw)                  # ends at the first subscription
    bad = tmp_path / "cut.ulg"
    bad.write_bytes(_cut_in_a_damaged_header(raw, cuts[-1], cuts[-1 - back]))
    took = _refused_promptly(bad)
    print(f"refused in {took:.3f} s")
    assert took < 60                        # it never returned before; the budget takes < 1 s


@pytest.mark.skipif(not PX4.is_file(), reason="no PX4 log in ../shared/data")
def test_the_px4_log_cut_inside_a_damaged_header_is_refused(tmp_path):
    raw = PX4.read_bytes()
    cuts = _definition_boundaries(raw)
    bad = tmp_path / "cut.ulg"
    at = cuts[len(cuts) // 2]
    bad.write_bytes(_cut_in_a_damaged_header(raw, at, max(c for c in cuts if c < at - 10000)))
    assert _refused_promptly(bad) < 60
