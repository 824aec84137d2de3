"""The report's family figures: taken from each family's ``figures``, a shared one drawn once."""

from quadsyn.controllers.base import REGISTRY, Family
from quadsyn.report.validate_report import family_figures


def test_families_sharing_a_figures_function_are_drawn_once_together(monkeypatch):
    calls = []

    def shared(artifacts, traces):
        calls.append((sorted(artifacts), sorted(traces)))
        return [("one figure", None)]

    def nothing(artifacts, traces):
        return []

    for t, fig in (("fam_a", shared), ("fam_b", shared), ("fam_c", nothing), ("fam_d", None)):
        monkeypatch.setitem(REGISTRY, t, Family(t, "motor", None, None, None, figures=fig))
    arts = {"a1": {"type": "fam_a"}, "b1": {"type": "fam_b"}, "a2": {"type": "fam_a"},
            "c1": {"type": "fam_c"}, "d1": {"type": "fam_d"}}
    traces = {("s", "a1"): 1, ("s", "b1"): 2, ("s", "c1"): 3, ("s", "d1"): 4}
    out = family_figures(arts, traces)
    assert calls == [(["a1", "a2", "b1"], [("s", "a1"), ("s", "b1")])]
    assert out == [("fam_a, fam_b", [("one figure", None)])]     # empty lists leave no section


def test_the_shipped_families_share_their_figures():
    assert REGISTRY["terminal_region_nmpc"].figures is REGISTRY["quasi_infinite_nmpc"].figures
    motor = {REGISTRY[t].figures for t in ("linear_mpc", "offset_free_mpc", "full_state_nmpc")}
    assert len(motor) == 1 and None not in motor
    assert REGISTRY["kinematic"].figures is None
