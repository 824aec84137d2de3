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


# -- closed-loop flights of a known tracking law (law recovery tests) --------------------------
LAW_T = 1 / 30
LAW_GAINS = {"K1": (0.8, 1.2, 1.5, 1.0), "K2": (1.5, 1.0, 0.8, 2.0),
             "K3": (1.2, 0.9, 1.5, 1.1), "K4": (0.6, 0.8, 1.0, 0.5)}
LAW_M, LAW_C = (0.3, 0.35, 0.4, 0.25), (0.8, 0.85, 0.9, 1.0)


def step_lissajous():
    """A Lissajous figure plus set-point jumps every 6 s: the saturations of eq. 25 and eq. 29
    are excited all along the flight, not only at its start (a Reference)."""
    import numpy as np

    from quadsyn.sim.references import Lissajous, Reference

    class StepLissajous(Reference):
        base = Lissajous([1.5, 1.5, 0.5, 0.5], [0.5, 0.9, 0.3, 0.4], [0, 0, 3, 0])
        jumps = np.array([[2.0, -1.5, 1.0, 1.2], [-2.0, 1.5, -1.0, -1.2]])

        def _eval(self, t):
            p, dp, ddp = self.base.eval(t)
            k = np.floor(t / 6.0).astype(int) % 2
            return p + self.jumps[k] * (t >= 6.0)[:, None], dp, ddp
    return StepLissajous()


def law_flight(kind="dynamic", damping="commanded", command_derivative="backward_difference",
               sensor_noise=0.01, command_noise=0.003, transient=True, seed=0, duration=40.0,
               gains=None, reference=None, x0=(1.0, -1.0, 3.5, 0.5, 0, 0, 0, 0)):
    """A closed-loop flight of a known law by quadsyn's own controllers, as the M100 logged it.

    The controller (``kind`` dynamic: eq. 29-30 with ``damping``, ``command_derivative`` and
    the flight computer's model LAW_M, LAW_C; kinematic: eq. 25) flies the identified-like
    model of quadsyn.synthetic (with its input delays) at 30 Hz on ``reference`` (default
    :func:`step_lissajous`) and sees the state with Gaussian sensor noise (``sensor_noise``);
    the log keeps what the controller saw, its kinematic command mu_c (eq. 25 on the same
    inputs, stored in single precision), the command sent with ``command_noise`` added, and
    with ``transient`` a start-up glitch of 0.15 e^(-k/4) m/s on u_l of both that the law does
    not explain. Returns a dict of arrays: t, eta, mu, mu_ref, mu_c, desired, desired_rate.
    """
    import numpy as np

    from quadsyn.controllers.baseline import DynamicCompensationController, KinematicController
    from quadsyn.controllers.laws import kinematic_law
    from quadsyn.models.velocity import VelocityModel
    from quadsyn.sim.closed_loop import simulate
    from quadsyn.synthetic import TRUE_DELAY, TRUE_PARAMS
    g = {k: np.asarray(v, float) for k, v in (gains or LAW_GAINS).items()}
    model = VelocityModel(TRUE_PARAMS, TRUE_DELAY)
    rng = np.random.default_rng(seed)
    if kind == "kinematic":
        ctrl = KinematicController("k", model, g["K1"], g["K2"], LAW_T, predict=False)
    else:
        ctrl = DynamicCompensationController(
            "d", model, g["K1"], g["K2"], g["K3"], g["K4"], LAW_T, predict=False,
            damping=damping, law_model=(np.array(LAW_M), np.array(LAW_C)),
            command_derivative=command_derivative)
    rows = []

    class Seen:
        name, level, period = ctrl.name, ctrl.level, ctrl.period
        diagnostics = property(lambda self: ctrl.diagnostics)

        def reset(self):
            ctrl.reset()
            rows.clear()

        def __call__(self, t, x, ref):
            y = x + sensor_noise * rng.standard_normal(8)
            u = ctrl(t, y, ref)
            p, dp, _ = ref.eval(t)
            rows.append((t, y, u.copy(), kinematic_law(y[:4], p, dp, g["K1"], g["K2"]), p, dp))
            return u
    ref = reference or step_lissajous()
    simulate(model, Seen(), ref, np.asarray(x0, float), duration, 0.01)
    t, y, u, mc, p, dp = (np.array(c) for c in zip(*rows))
    u = u + command_noise * rng.standard_normal(u.shape)
    if transient:
        glitch = 0.15 * np.exp(-np.arange(t.shape[0]) / 4.0)
        u[:, 0] += glitch
        mc[:, 0] += glitch
    mc = mc.astype(np.float32).astype(float)
    return {"t": t, "eta": y[:, :4], "mu": y[:, 4:], "mu_ref": u, "mu_c": mc, "desired": p,
            "desired_rate": dp}


def law_log(with_mu_c=True, **kwargs):
    """:func:`law_flight` as a FlightLog (``with_mu_c=False``: without the kinematic command)."""
    from quadsyn.logs.flightlog import make_flight_log
    d = law_flight(**kwargs)
    return make_flight_log("synthetic-law", d["t"], d["eta"], d["mu_ref"], mu=d["mu"],
                           desired=d["desired"], desired_rate=d["desired_rate"],
                           mu_c=d["mu_c"] if with_mu_c else None)


LAW_COLUMNS = ("t", "x", "y", "z", "psi", "u_l", "u_m", "u_n", "omega", "u_l_ref", "u_m_ref",
               "u_n_ref", "omega_ref", "u_l_c", "u_m_c", "u_n_c", "omega_c", "x_d", "y_d", "z_d",
               "psi_d", "x_d_dot", "y_d_dot", "z_d_dot", "psi_d_dot")


def write_law_csv(path, d):
    """A :func:`law_flight` dict as a canonical CSV log (every optional signal mapped)."""
    import numpy as np
    import pandas as pd
    data = np.column_stack([d["t"], d["eta"], d["mu"], d["mu_ref"], d["mu_c"], d["desired"],
                            d["desired_rate"]])
    pd.DataFrame(data, columns=LAW_COLUMNS).to_csv(path, index=False, float_format="%.17g")
    return path


def _sweep_model():
    import numpy as np

    from quadsyn.models.velocity import VelocityModel, diagonal_params
    return VelocityModel(diagonal_params([0.24, 0.23, 0.34, 0.19], [0.90, 0.94, 0.94, 1.05]),
                         np.array([0.2, 0.2, 0.15, 0.1]))


# a small diagonal model and a Gauss-Markov disturbance for the sweep tests (local and Dask)
SWEEP_MODEL = _sweep_model()
SWEEP_DISTURBANCE = {"sample_step_s": 1 / 30, "axes": {
    "u_l": {"sigma": 0.1, "tau_c_s": 0.8}, "u_m": {"sigma": 0.1, "tau_c_s": 0.6},
    "u_n": {"sigma": 0.2, "tau_c_s": None}, "omega": {"sigma": 0.05, "tau_c_s": 0.3}}}

