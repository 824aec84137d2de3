"""``quadsyn simulate-log``: fly a scripted excitation on a (high-fidelity) plant, write a log.

The recipe's ``simulate_log`` section (parsed by :mod:`quadsyn.simulate_log_spec`) names a
velocity-level plant (any of :data:`quadsyn.sim.plants.PLANTS` with its options: wind,
disturbance, mismatch, latency), the
excitation (random-amplitude square waves per axis, like the M100 identification flights and
:func:`quadsyn.synthetic.square_wave_commands`), the duration, the nominal log rate, the timing
jitter of the logging loop, white measurement noise and the seed. The commands are sent at the
jittered log instants and held; the plant is integrated exactly through its delays
(:func:`quadsyn.sim.closed_loop.simulate`) and the controller's view (pose, body velocity) is
recorded at the same instants. The output is a canonical CSV log (t, x, y, z, psi, vx, vy, vz,
psi_rate in the world frame, u_l_ref ... omega_ref) that ``quadsyn identify`` reads.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from ..artifacts import _umask
from ..errors import OutputError, RecipeError
from ..sim.closed_loop import simulate
from ..sim.perturbations import realize, streams
from ..sim.plants import PlantSource, with_latency
from ..simulate_log_spec import SimulateLogConfig


class _Script:
    """A 'controller' that sends the scripted command of each instant and records what it saw."""

    def __init__(self, t: np.ndarray, commands: np.ndarray, period: float):
        self.t, self.commands, self.period = t, commands, period
        self.diagnostics: dict = {}
        self.seen: list = []

    def reset(self):
        self.seen = []

    def __call__(self, t, y, ref):
        k = min(int(np.searchsorted(self.t, t - 1e-9)), len(self.t) - 1)
        self.seen.append(np.array(y, float))
        return self.commands[k]


class _NoReference:
    def eval(self, t):
        z = np.zeros((np.size(t), 4))
        return (z, z, z) if np.ndim(t) else (z[0], z[0], z[0])


def simulated_flight(cfg: SimulateLogConfig, source: PlantSource | None = None) -> dict:
    """t (N,), eta (N, 4), mu (N, 4) (noisy), mu_ref (N, 4), v_world (N, 4) of the flight."""
    from ..sim.sweep import draw_seed
    from ..synthetic import square_wave_commands
    seq = draw_seed("simulate_log", str(cfg.out), 0, cfg.seed)
    rngs = streams(seq)
    rng = np.random.default_rng(seq.spawn(1)[0])
    n = int(cfg.duration_s * cfg.rate_hz)
    steps = (1.0 + cfg.jitter * rng.uniform(-1, 1, n - 1)) / cfg.rate_hz
    t = np.concatenate([[0.0], np.cumsum(steps)])
    mu_ref = square_wave_commands(t, rng, cfg.excitation.amplitude, tuple(cfg.excitation.hold_s))
    spec = cfg.plant
    source = source or PlantSource("simulate_log.plant")
    factors = spec.mismatch.draw(rngs["mismatch"]) if spec.mismatch is not None and \
        not spec.mismatch.from_stderr else None
    plant = with_latency(spec.make(source, factors, rngs["mismatch"]), spec.latency_s)
    duration = float(t[-1]) + 0.5 * cfg.dt
    n_steps = int(np.ceil(duration / cfg.dt))
    block = spec.disturbance_block(source) if spec.disturbance == "identified" else None
    real = realize(spec, rngs, n_steps, cfg.dt, 1.0 / cfg.rate_hz, duration, block)
    script = _Script(t, mu_ref, 1.0 / cfg.rate_hz)
    simulate(plant, script, _NoReference(), cfg.initial.state(plant), n_steps * cfg.dt, cfg.dt,
             samples=t, input_disturbance=real.input_disturbance, wind=real.wind)
    Y = np.array(script.seen)
    if Y.shape[0] != n or not np.all(np.isfinite(Y)):
        raise RecipeError("simulate_log: the plant diverged under the excitation (lower "
                          "simulate_log.excitation.amplitude)")
    nz = cfg.noise
    eta = Y[:, :4] + np.array([nz.position_std_m] * 3 + [nz.yaw_std_rad]) * \
        rng.standard_normal((n, 4))
    mu = Y[:, 4:8] + np.array([nz.velocity_std_mps] * 3 + [nz.yaw_rate_std_rps]) * \
        rng.standard_normal((n, 4))
    c, s = np.cos(eta[:, 3]), np.sin(eta[:, 3])
    v_world = np.column_stack([c * mu[:, 0] - s * mu[:, 1], s * mu[:, 0] + c * mu[:, 1],
                               mu[:, 2], mu[:, 3]])
    return {"t": t, "eta": eta, "mu": mu, "mu_ref": mu_ref, "v_world": v_world}


def run_simulate_log(recipe, out: Path | None = None, force: bool = False) -> Path:
    """Write the recipe's simulated log (``simulate_log.out``, or ``out``); return its path.

    An existing file is replaced only with ``force`` (never a folder or a special file): the
    path may name a user's log.
    """
    from ..synthetic import to_csv_frame
    cfg = recipe.simulate_log
    if cfg is None:
        raise RecipeError(f"{recipe.path}: has no simulate_log section")
    target = Path(out) if out is not None else cfg.resolved_out
    if target.exists() or target.is_symlink():
        if not target.is_file():
            raise OutputError(f"{target}: exists and is not a regular file; choose another --out")
        if not force:
            raise OutputError(f"{target}: exists; simulate-log does not replace a file unless "
                              "given --force (or choose another --out)")
    d = simulated_flight(cfg, PlantSource.from_file("simulate_log.plant", recipe.model))
    tmp = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        with os.fdopen(fd, "w") as fh:               # a name only this call holds
            fh.write(to_csv_frame(d).to_csv(index=False, float_format="%.6f"))
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)                      # no partial log is ever left behind
    except OSError as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)        # made by this call: ours
        raise OutputError(f"{target}: cannot write the simulated log ({exc.strerror})") from None
    return target
