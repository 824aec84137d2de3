"""Controllers built from their synthesized YAML: a hand-edited file is refused with one line."""

from pathlib import Path

import pytest
import yaml

from quadsyn.errors import RecipeError
from quadsyn.stages.fly import build_controller

KIN = Path(__file__).resolve().parents[1] / "hostile" / "corpus" / "_shared" / "ctrl" / "kin.yaml"


def _edited(**changes):
    art = yaml.safe_load(KIN.read_text())
    for k, v in changes.items():
        if v is None:
            del art[k]
        else:
            art[k] = v
    return art


def test_synthesized_file_builds():
    c = build_controller("kin", _edited())
    assert c.period == pytest.approx(1 / 30)


@pytest.mark.parametrize("changes,message", [
    ({"K1": None}, r"^kin.yaml: missing required key 'K1'$"),
    ({"model": None}, r"^kin.yaml: missing required key 'model'$"),
    ({"K1": "big"}, r"^kin.yaml: K1 should be a number or a list of numbers but is 'big'$"),
    ({"K2": [1, 2]}, r"^kin.yaml: K2 has shape \(2,\) but should be \(4,\)$"),
    # a period of 1e-9 s sized the command history by delay / period: minutes, then memory
    ({"period_s": 1e-9}, r"kin.yaml: period_s should be at least 0.001 \(s; a loop runs at "
                         r"0.1 Hz to 1 kHz\) but is 1e-09"),
    ({"period_s": "fast"}, r"kin.yaml: period_s should be a number but is 'fast'"),
])
def test_hand_edited_controller_refused(changes, message):
    with pytest.raises(RecipeError, match=message):
        build_controller("kin", _edited(**changes))


def test_negative_model_delay_names_file_and_key():
    art = _edited()
    art["model"]["delay_s"]["u_l"] = -0.3
    with pytest.raises(RecipeError, match=r"kin.yaml: model: delay_s.u_l should be "
                                          r"between 0 and 10"):
        build_controller("kin", art)
