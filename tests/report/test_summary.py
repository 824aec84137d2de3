"""The verdict across draws and plants (issue 22, item 1): paired wins by hand, the Wilson
interval against its closed form, and the sentences that say when the winner changes."""

import pandas as pd
import pytest

from quadsyn.evaluate.sweep_stats import paired_ranking, wilson
from quadsyn.report.summary import summary_sentences, sweep_sentence


def _table(values: dict, failed=()):
    rows = []
    for c, vs in values.items():
        for i, v in enumerate(vs):
            rows.append({"scenario": "s", "controller": c, "draw": i, "seed": 0,
                         "ok": (c, i) not in failed, "steady_rmse_position": v})
    return pd.DataFrame(rows)


def test_wilson_interval_closed_form():
    # 5 of 6: centre (p + z^2/2n) / (1 + z^2/n), half z sqrt(p q / n + z^2 / 4n^2) / (1 + z^2/n)
    lo, hi = wilson(5, 6)
    assert (lo, hi) == pytest.approx((0.43649, 0.96995), abs=1e-5)
    assert wilson(0, 0) == (0.0, 1.0)


def test_paired_wins_ties_and_failed_draws():
    t = _table({"nmpc": [1.0, 1.0, 3.0, 1.0, 1.0], "kin": [2.0, 1.0, 2.0, 2.0, 0.5]},
               failed={("kin", 4)})
    r = paired_ranking(t, "s", "steady_rmse.position")
    # draw 0 and 3 nmpc, draw 1 a tie (1/2 each), draw 2 kin, draw 4 dropped (kin failed)
    assert r["draws"] == 4 and r["dropped"] == 1
    assert r["controllers"]["nmpc"]["wins"] == 2.5 and r["controllers"]["kin"]["wins"] == 1.5
    assert r["controllers"]["nmpc"]["p_best"] == pytest.approx(0.625)
    assert r["controllers"]["nmpc"]["median"] == 1.0             # over its 5 successful runs
    assert r["controllers"]["kin"]["median"] == 2.0              # over its 4
    assert r["best"] == "nmpc"
    assert paired_ranking(t, "s", "settling_time_s") is None    # not in the draws table


def test_a_sweep_verdict_states_its_confidence():
    sure = {"sweep_ranking": paired_ranking(
        _table({"a": [1.0] * 30, "b": [2.0] * 30}), "s", "steady_rmse.position")}
    s = sweep_sentence("s", sure)
    assert s.startswith("s, over 30 paired draws: a is best in 30 (100 %, 95 % interval 89–100 "
                        "%), against b 0")
    assert s.endswith("Confident: it wins most realizations.")
    unsure = {"sweep_ranking": paired_ranking(
        _table({"a": [1, 2, 1, 2, 1, 2], "b": [2, 1, 2, 1, 2, 1.5]}), "s",
        "steady_rmse.position")}
    assert "Not decided by these draws" in sweep_sentence("s", unsure)


def _entry(plant, plan, a, b):
    return {"plant": plant, "flight_plan": plan, "rank_by": "steady_rmse.position",
            "controllers": {"kin": {"steady_rmse": {"position": a}},
                            "dyn": {"steady_rmse": {"position": b}}}}


def test_a_winner_that_flips_with_the_plant_is_named():
    m = {"scenarios": {"eight-model": _entry("model", "p", 0.0831, 0.0153),
                       "eight-rigid-body": _entry("rigid_body", "p", 0.0356, 0.1155)}}
    out = summary_sentences(m)
    assert out[0] == ("dyn wins on the identified model (eight-model), kin wins on the "
                      "rigid-body plant (eight-rigid-body): the ranking depends on the plant. "
                      "Choose on the plant closest to the vehicle, or on the one that is not "
                      "the design model.")
    assert out[1].startswith("Judged on one nominal run (no sweep): eight-model, "
                             "eight-rigid-body")
    # different flight plans: the winner changes across scenarios, not with the plant
    m["scenarios"]["eight-rigid-body"]["flight_plan"] = "q"
    assert summary_sentences(m)[0] == ("The winner changes across scenarios: dyn on "
                                       "eight-model, kin on eight-rigid-body.")
    m["scenarios"]["eight-rigid-body"]["controllers"]["lqr"] = {"steady_rmse": {"position": 1}}
    assert summary_sentences(m)[0].startswith("Winners by scenario (each flies its own set of "
                                              "controllers): dyn on eight-model")
    m = {"scenarios": {"a": _entry("model", "p", 0.01, 0.02),
                       "b": _entry("rigid_body", "p", 0.01, 0.03)}}
    assert summary_sentences(m)[0] == "kin wins every scenario (2)."


def test_settling_in_words():
    from quadsyn.report.validate_report import settling_text
    assert settling_text({"settling_time_s": 0.0}) == "0 s (started inside the band)"
    assert settling_text({"settling_time_s": 1.25}) == "1.25"
    on_ref = {"settling_time_s": None, "windows": {"segments": [{"change": 0.0}]}}
    assert settling_text(on_ref) == "never (left the band it started in)"
    assert settling_text({"settling_time_s": None,
                          "windows": {"segments": [{"change": 0.4}]}}) == "never"
