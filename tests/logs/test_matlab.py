import warnings

import numpy as np
import pytest
import scipy.io as sio

from quadsyn.errors import LogError
from quadsyn.logs.flightlog import DataWarning
from quadsyn.logs.readers import read_entry, read_log
from quadsyn.recipe import LogEntry
from quadsyn.synthetic import synthetic_flight, to_csv_frame

VARS = {"dt": "dt", "x": "h[0]", "y": "h[1]", "z": "h[2]", "psi": "h[3]",
        "vx": "hp[0]", "vy": "hp[1]", "vz": "hp[2]", "psi_rate": "hp[3]",
        "u_l_ref": "vref[0]", "u_m_ref": "vref[1]", "u_n_ref": "vref[2]",
        "omega_ref": "vref[3]"}


def write_pair(tmp_path):
    """A flight as a .mat in its own layout (4xN matrices, one sample longer) and as CSV."""
    d = synthetic_flight(duration_s=20, seed=3, jitter=0.2)
    n = d["t"].shape[0]
    dt = np.append(np.diff(d["t"]), 0.033)
    extra = lambda a: np.hstack([a.T, a.T[:, -1:]])   # noqa: E731  one sample longer
    sio.savemat(tmp_path / "f.mat", {"dt": dt[None, :], "h": extra(d["eta"]),
                                     "hp": extra(d["v_world"]), "vref": d["mu_ref"].T})
    to_csv_frame(d).to_csv(tmp_path / "f.csv", index=False)
    return n


def test_mapped_mat_reads_to_the_same_log_as_its_csv_twin(tmp_path):
    n = write_pair(tmp_path)
    with pytest.warns(DataWarning,
                      match=rf"cut to the shortest, {n} samples: h\[0\] \({n + 1}\)"):
        m = read_log(tmp_path / "f.mat", variables=VARS)
    c = read_log(tmp_path / "f.csv")
    assert m.n == c.n == n
    np.testing.assert_allclose(m.t, c.t, atol=1e-9)       # t = cumsum(dt)
    np.testing.assert_allclose(m.mu, c.mu, atol=1e-9)
    np.testing.assert_allclose(m.mu_ref, c.mu_ref)
    np.testing.assert_allclose(m.eta, c.eta)


@pytest.mark.parametrize("change, message", [
    ({"x": "nope[0]"}, r"variables.x names variable 'nope', which the file does not have"),
    ({"x": "h[7]"}, r"variables.x = 'h\[7\]': variable 'h' has only 4 rows"),
    ({"x": "h"}, r"variables.x: variable 'h' has shape \(4, \d+\); give a row, e.g. h\[0\]"),
    ({"speed": "h[0]"}, r"maps unknown canonical name 'speed' \(expected one of t, dt, x, "),
    # a misspelt name gets the closest one, not the list of all 30 (the line stays short)
    ({"ome\"a_ref": "h[0]"}, r"maps unknown canonical name 'ome\"a_ref' \(did you mean "
                             r"'omega_ref'\?\)$"),
    ({"dt": None}, r"has no time: map 't'"),
])
def test_mapped_mat_errors_name_the_key(tmp_path, change, message):
    write_pair(tmp_path)
    v = {k: val for k, val in {**VARS, **change}.items() if val is not None}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        with pytest.raises(LogError, match=message):
            read_log(tmp_path / "f.mat", variables=v)


def test_a_mapping_for_another_format_is_refused(tmp_path):
    write_pair(tmp_path)
    e = LogEntry(tmp_path / "f.mat", columns={"t": "time"}, key="identify.logs[0]",
                 explicit=("columns",))
    with pytest.raises(LogError, match=r"identify.logs\[0\].columns applies to csv logs but "
                                       r"this log is mat"):
        read_entry(e)


def test_kinematic_command_and_desired_rate_are_carried_mat_and_csv(tmp_path):
    # the optional groups: u_l_c .. omega_c (body) and x_d_dot .. psi_d_dot (world), kept as
    # logged (cut with the other signals, never rotated) in .mat and CSV alike
    n = write_pair(tmp_path)
    d = sio.loadmat(tmp_path / "f.mat")
    rng = np.random.default_rng(1)
    vc, hdp = rng.normal(size=(4, n)), rng.normal(size=(4, n))
    sio.savemat(tmp_path / "g.mat", {**{k: v for k, v in d.items() if not k.startswith("__")},
                                     "vc": vc, "hdp": hdp})
    names = ("u_l_c", "u_m_c", "u_n_c", "omega_c"), ("x_d_dot", "y_d_dot", "z_d_dot",
                                                     "psi_d_dot")
    v = {**VARS, **{c: f"vc[{i}]" for i, c in enumerate(names[0])},
         **{c: f"hdp[{i}]" for i, c in enumerate(names[1])}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        m = read_log(tmp_path / "g.mat", variables=v)
        plain = read_log(tmp_path / "f.mat", variables=VARS)
    np.testing.assert_array_equal(m.mu_c, vc.T)
    np.testing.assert_array_equal(m.desired_rate, hdp.T)
    assert plain.mu_c is None and plain.desired_rate is None
    assert m.slice(5).mu_c.shape == (n - 5, 4)
    import pandas as pd
    frame = pd.read_csv(tmp_path / "f.csv")
    for i, c in enumerate(names[0]):
        frame[c] = vc[i]
    frame["xd1"] = hdp[0]
    for i, c in enumerate(names[1][1:], start=1):
        frame[c] = hdp[i]
    frame.to_csv(tmp_path / "g.csv", index=False)
    c = read_log(tmp_path / "g.csv", columns={"x_d_dot": "xd1"})
    np.testing.assert_array_equal(c.mu_c, vc.T)
    np.testing.assert_array_equal(c.desired_rate, hdp.T)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        with pytest.raises(LogError, match=r"variables has u_l_c but not 'u_m_c' \(kinematic "
                                           r"command: needs u_l_c, u_m_c, u_n_c, omega_c\)"):
            read_log(tmp_path / "g.mat", variables={**VARS, "u_l_c": "vc[0]"})
