"""Tests of the motor-level report figures."""

import numpy as np
import pytest

from quadsyn.controllers import linear_mpc as lm
from quadsyn.controllers import synthesize_entry
from quadsyn.controllers.motor_figures import figures
from quadsyn.models import rigid_body as rb
from quadsyn.sim.closed_loop import simulate
from quadsyn.sim.references import Steps


@pytest.fixture(scope="module")
def art():
    return synthesize_entry({"name": "lmpc", "type": "linear_mpc", "samples": 100}, "c")


def test_figures_cover_terminal_sets_and_traces(art):
    plant = rb.RigidBodyPlant(rb.ME425)
    res = simulate(plant, lm.build(art), Steps([0], [[1, 0, 0, 0]]), np.zeros(12), 2.0, 0.01)
    df = res.to_dataframe()
    out = figures({"lmpc": art, "other": {"level": "velocity"}},
                  {("step", "lmpc"): df, ("step", "other"): df})
    titles = [t for t, _ in out]
    assert titles == ["lmpc: terminal sets"]          # traces are drawn by the page itself
    ts_fig = out[0][1]
    assert len(ts_fig.axes) == 6
    # the x-subsystem (pitch, v_x) projection is a closed polygon inside the 1.8 deg bound,
    # drawn in degrees
    patch = ts_fig.axes[0].patches[0].get_xy()
    assert np.abs(patch[:, 0]).max() <= 1.8 + 1e-7
    assert np.abs(patch[:, 0]).max() > 0.5                # degrees, not radians (0.031)
    # a second artifact with the same sets shares the figure
    twin = {**art, "name": "twin"}
    out = figures({"lmpc": art, "twin": twin}, {})
    assert [t for t, _ in out] == ["lmpc, twin: terminal sets"]
