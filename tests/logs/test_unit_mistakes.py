"""Velocities in the wrong unit are caught where the data enters (make_flight_log): warned
about when the scale is off by a factor (x2, x0.5), refused when it is gross (km/h)."""

import warnings

import numpy as np
import pytest
from helpers import M100, needs_m100

from quadsyn.errors import LogError
from quadsyn.logs.flightlog import DataWarning, make_flight_log
from quadsyn.synthetic import synthetic_flight


@pytest.fixture(scope="module")
def flight():
    return synthetic_flight(duration_s=40, seed=3, jitter=0.1, noise=(0.02, 0.01))


def _read(d, scale_mu=1.0, world=False, scale_cmd=1.0):
    kw = {"v_world": d["v_world"] * np.array([scale_mu] * 3 + [1.0])} if world else \
        {"mu": d["mu"] * np.array([scale_mu] * 3 + [1.0])}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DataWarning)
        make_flight_log("f.csv", d["t"], d["eta"], d["mu_ref"] * scale_cmd, **kw)
    return [str(w.message) for w in caught if issubclass(w.category, DataWarning)]


@pytest.mark.parametrize("world", [False, True])
def test_clean_log_passes_without_a_word(flight, world):
    assert _read(flight, world=world) == []


@pytest.mark.parametrize("world", [False, True])
@pytest.mark.parametrize("factor,name", [(2.0, "x2"), (0.5, "x0.5")])
def test_velocities_off_by_two_are_warned_about_naming_the_factor(flight, world, factor, name):
    said = _read(flight, factor, world)
    axes = ("vx", "vy", "vz") if world else ("u_l", "u_m", "u_n")
    assert len(said) == 3, said
    for axis, msg in zip(axes, said):
        assert msg.startswith(f"f.csv: {axis}: the logged velocity is ")
        assert f"are the velocities {name}?" in msg


@pytest.mark.parametrize("world", [False, True])
def test_velocities_in_kmh_are_refused(flight, world):
    with pytest.raises(LogError, match=r"f\.csv: (u_l|vx): the logged velocity is 3\.\d+ times "
                                       r".*are the velocities in km/h \(x3\.6\)\?"):
        _read(flight, 3.6, world)


def test_yaw_rate_in_degrees_is_refused(flight):
    mu = flight["mu"].copy()
    mu[:, 3] = np.rad2deg(mu[:, 3])
    with pytest.raises(LogError, match=r"omega: .*are the yaw rates in degrees"):
        make_flight_log("f.csv", flight["t"], flight["eta"], flight["mu_ref"], mu=mu)


def test_one_column_off_is_named_alone(flight):
    mu = flight["mu"].copy()
    mu[:, 1] *= 2
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DataWarning)
        make_flight_log("f.csv", flight["t"], flight["eta"], flight["mu_ref"], mu=mu)
    said = [str(w.message) for w in caught]
    assert len(said) == 1 and said[0].startswith("f.csv: u_m:"), said


def test_commands_are_not_checked_here(flight):
    # the commands have no second measurement in the log: their scale shows in the identified
    # static gain (tests/identify/test_plausibility.py)
    assert _read(flight, scale_cmd=10.0) == []


def test_velocity_of_opposite_sign_is_refused(flight):
    with pytest.raises(LogError, match=r"opposite sign: check the frame"):
        _read(flight, -1.0)


def _test4(tmp_path, axis=None, factor=1.0):
    import scipy.io as sio
    d = {k: v for k, v in sio.loadmat(M100 / "Test4.mat").items() if not k.startswith("__")}
    if axis is not None:
        d["hp"] = d["hp"].astype(float)
        d["hp"][axis] *= factor
    path = tmp_path / "Test4.mat"
    sio.savemat(path, d)
    from quadsyn.logs.readers import read_log
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DataWarning)
        read_log(path, "mat")
    return [str(w.message) for w in caught if issubclass(w.category, DataWarning)
            and "velocit" in str(w.message)]


@needs_m100
def test_one_slow_axis_doubled_is_warned_against_the_other_axes(tmp_path):
    """Test4's y velocity reads 0.65 of its position's derivative when clean (the logger's):
    doubled it is 1.3, inside the per-axis band; against x (0.78) and z (0.86) it stands apart
    (spread 1.3 / 0.78 = 1.67 > AXIS_SPREAD), and the warning names vy and the factor."""
    assert _test4(tmp_path) == []
    said = _test4(tmp_path, axis=1, factor=2.0)
    assert len(said) == 1, said
    assert said[0].startswith(f"{tmp_path / 'Test4.mat'}: vy: the logged velocity is 1.3 times "
                              "the derivative of the logged position, against vx 0.782, vz "
                              "0.855 on the other axes (clean logs spread by 1.42 at most): are "
                              "the vy velocities x2?"), said[0]
