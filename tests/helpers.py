import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"
M100 = SHARED / "m100"
PX4 = SHARED / "px4" / "sample_log_small.ulg"


def run_cli(*args, cwd=None):
    """Run the quadsyn CLI in a subprocess; returns (exit code, stdout, stderr)."""
    p = subprocess.run([sys.executable, "-m", "quadsyn.cli", *map(str, args)],
                       capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


needs_m100 = pytest.mark.skipif(not (M100 / "Test2.mat").is_file(),
                                reason="real M100 logs not found in ../shared/data")


class PredictionRecorder:
    """Wrap a delay-compensating velocity controller: at every call record (t, x, the state
    the controller predicts at t + tau_j for every axis j, the OCP history, the command sent)."""

    def __init__(self, ctrl):
        self.ctrl, self.period, self.calls = ctrl, ctrl.period, []

    def reset(self):
        self.ctrl.reset()
        self.calls = []

    @property
    def diagnostics(self):
        return self.ctrl.diagnostics

    def __call__(self, t, x, ref):
        c = self.ctrl
        predicted = c.predictor.predict(x, c.history[: c.predictor.K])
        hist = c.history.copy()
        u = c(t, x, ref)
        self.calls.append((t, x.copy(), predicted, hist, u.copy()))
        return u


def fine_delayed_states(model, t, x, sent_t, sent_u, times, step=1e-3):
    """The plant's state at each of ``times`` (>= t), integrated finely from x(t) = x with the
    commands sent at ``sent_t`` (values ``sent_u``) through the plant's input delays, commands
    after t equal to the last one sent (what the controller assumes); zeros before the first."""
    import numpy as np

    from quadsyn.sim.rk4 import DelayedHold, rk4_step
    hold = DelayedHold(np.asarray(sent_t, float), np.asarray(sent_u, float), model.delay_s,
                       before=np.zeros(4))
    out, xs, t0 = {}, np.asarray(x, float).copy(), t
    for tt in sorted(set(times)):
        for a, b, u in hold.pieces(t0, tt):
            n = max(1, int(np.ceil((b - a) / step)))
            for _ in range(n):
                xs = rk4_step(model.f, xs, u, (b - a) / n)
        out[tt], t0 = xs.copy(), tt
    return np.array([out[tt] for tt in times])
