"""The replay's law check: a controller called on a logged flight's states against its logged
command (quadsyn.sim.law_agreement)."""

import numpy as np
import pytest
from helpers import LAW_C, LAW_GAINS, LAW_M, LAW_T, law_log, step_lissajous

from quadsyn.controllers.baseline import DynamicCompensationController, KinematicController
from quadsyn.models.velocity import VelocityModel
from quadsyn.sim.law_agreement import disagreement_message, law_agreement
from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS

G = {k: np.asarray(v, float) for k, v in LAW_GAINS.items()}


@pytest.fixture(scope="module")
def log():
    return law_log(transient=False)


def _flown(**over):
    opts = {"damping": "commanded", "law_model": (np.array(LAW_M), np.array(LAW_C)),
            "command_derivative": "backward_difference", **over}
    return DynamicCompensationController("d", VelocityModel(TRUE_PARAMS, TRUE_DELAY), G["K1"],
                                         G["K2"], G["K3"], G["K4"], LAW_T, predict=False,
                                         **opts)


def test_the_flown_law_agrees_to_the_command_noise(log):
    # the log's command is the law's plus N(0, 0.003^2): p99 |difference| = 2.576 * 0.003
    a = law_agreement(_flown(), log, step_lissajous())
    assert a["agrees"]
    for v in a["axes"].values():
        assert v["p99"] == pytest.approx(2.576 * 0.003, rel=0.15)


@pytest.mark.parametrize("other", ["measured damping", "kinematic law"])
def test_another_law_disagrees_and_says_by_how_much(log, other):
    ctrl = (_flown(damping="measured") if other == "measured damping" else
            KinematicController("k", VelocityModel(TRUE_PARAMS, TRUE_DELAY), G["K1"], G["K2"],
                                LAW_T, predict=False))
    a = law_agreement(ctrl, log, step_lissajous())
    assert not a["agrees"] and a["worst_p99_ratio"] > 0.05
    msg = disagreement_message("s", "k", log.source, a)
    assert msg.startswith("scenario 's': controller 'k' does not fly the law of synthetic-law")
    assert f"on {a['worst_axis']} (" in msg


def test_a_controller_of_another_level_is_not_compared(log):
    class Motor:
        level = "motor"
    assert law_agreement(Motor(), log, step_lissajous()) is None
