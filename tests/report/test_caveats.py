"""The flags beside a verdict (issue 22, item 2): each computed from the metrics, with its
number, on hand-built scenarios whose answer is known."""

import numpy as np

from quadsyn.controllers.base import Constraints
from quadsyn.report.caveats import caveats, constraint_caveat, step_time_caveats


def _run(steady, transient=0.1, tv=1.0, tilt=None, settle=1.0, p95=1.0, mx=2.0, diags=None,
         beyond=None):
    m = {"windows": {"steady_rmse": {"position": steady},
                     "transient_rmse": {"position": transient}},
         "steady_rmse": {"position": steady},
         "chattering": {"total_variation_per_s": {"u_l_ref": tv, "u_m_ref": 0.0}},
         "max_tilt_deg": tilt, "settling_time_s": settle,
         "step_time_ms": {"p95": p95, "max": mx}, "control_period_s": {"requested": 0.02},
         "diagnostics": diags or {}}
    if beyond:
        m["extrapolation"] = beyond
    return m


def _entry(**controllers):
    return {"steady_after_s": 3.0, "controllers": controllers}


KEY = "steady_rmse.position"


def test_a_clean_win_has_no_flags():
    e = _entry(a=_run(0.01), b=_run(0.02))
    assert caveats(e, KEY, {}, design_only=False) == []


def test_worse_transient_and_chattering_against_the_next_best():
    e = _entry(a=_run(0.01, transient=0.5, tv=14.25), b=_run(0.02, transient=0.2, tv=1.05))
    flags = caveats(e, KEY, {}, design_only=False)
    assert flags[0] == ("a has a worse transient than b: transient RMSE 0.5 m against 0.2 m "
                        "(2.5×)")
    assert flags[1] == "a chatters: its commands travel 14.2 per s against 1.05 for b (14×)"
    # just under the multiples: not flagged
    e = _entry(a=_run(0.01, transient=0.24, tv=3.1), b=_run(0.02, transient=0.2, tv=1.05))
    assert caveats(e, KEY, {}, design_only=False) == []


def test_late_settling_tilt_extrapolation_and_the_design_model():
    beyond = {"u_l": {"flown": [0.4, 3.05], "identified": [-0.64, 0.62]}}
    e = _entry(a=_run(0.01, tilt=22.0, settle=4.7, beyond=beyond), b=_run(0.02, tilt=18.0))
    assert caveats(e, KEY, {}, design_only=True) == [
        "a tilts up to 22 deg against 18 deg for b",
        "a settles at 4.7 s, after its steady window opened at 3 s: its steady-state figures "
        "include its transient",
        "a commands beyond the range the model was identified on: u_l 0.4 to 3.05 (identified "
        "-0.64 to 0.62): extrapolated",
        "flown only on the design model: validate on another plant (rigid_body, mismatch, a "
        "replayed log) before trusting the ranking"]


def test_tilt_is_a_caveat_only_where_it_is_more():
    for a, b in ((19.0, 18.0), (9e-16, None), (0.9, 0.1)):
        assert caveats(_entry(a=_run(0.01, tilt=a), b=_run(0.02, tilt=b)), KEY, {},
                       design_only=False) == []


def test_step_time_over_the_period():
    cs = {"slow": _run(0.1, p95=25.0, mx=30.0), "spike": _run(0.1, p95=5.0, mx=246.0,
                                                                  diags={"status_solved_steps": 9,
                                                                         "control_steps": 9}),
          "law": _run(0.1, p95=0.2, mx=55.0, diags={"status_closed_form_steps": 9,
                                                     "control_steps": 9})}
    # the closed-form law's 55 ms spike is the machine's, not flagged
    assert step_time_caveats(cs) == [
        "slow's step takes up to 30 ms (p95 25 ms, measured on this machine) against its 20 ms "
        "period: it cannot run in real time",
        "spike's step takes up to 246 ms (p95 5 ms, measured on this machine) against its 20 "
        "ms period: its worst steps overrun"]


def test_unequal_tilt_bounds_are_stated_side_by_side():
    lim2, lim30 = np.deg2rad(2.0), np.deg2rad(30.0)
    c = {"lmpc": Constraints(np.zeros(4), np.ones(4), None,
                             {"alpha": (-lim2, lim2), "beta": (-lim2, lim2)}),
         "nmpc": Constraints(np.zeros(4), np.ones(4), None,
                             {"alpha": (-lim30, lim30), "beta": (-lim30, lim30)})}
    text = constraint_caveat(["nmpc", "lmpc"], c)
    assert text.startswith("compared under unequal constraints: nmpc: u_min [0, 0, 0, 0]; "
                           "u_max [1, 1, 1, 1]; alpha in [-30, 30] deg")
    assert "nmpc: " in text and "alpha in [-30, 30] deg" in text
    assert "lmpc: " in text and "alpha in [-2, 2] deg" in text
    assert constraint_caveat(["lmpc"], c) is None
    same = {"a": c["lmpc"], "b": c["lmpc"]}
    assert constraint_caveat(["a", "b"], same) is None
