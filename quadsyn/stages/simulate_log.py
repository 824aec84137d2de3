"""``quadsyn simulate-log``: fly a scripted excitation on a (high-fidelity) plant, write a log.

The recipe's ``simulate_log`` section names a velocity-level plant (any of
:data:`quadsyn.sim.plants.PLANTS` with its options: wind, disturbance, mismatch, latency), the
excitation (random-amplitude square waves per axis, like the M100 identification flights and
:func:`quadsyn.synthetic.square_wave_commands`), the duration, the nominal log rate, the timing
jitter of the logging loop, white measurement noise and the seed. The commands are sent at the
jittered log instants and held; the plant is integrated exactly through its delays
(:func:`quadsyn.sim.closed_loop.simulate`) and the controller's view (pose, body velocity) is
recorded at the same instants. The output is a canonical CSV log (t, x, y, z, psi, vx, vy, vz,
psi_rate in the world frame, u_l_ref ... omega_ref) that ``quadsyn identify`` reads.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import OutputError, RecipeError
from ..sim.closed_loop import simulate
from ..sim.perturbations import realize, streams
from ..sim.plants import PlantSource, parse_plant, plant_initial, plant_level, with_latency
from ..spec import (
    Spec,
    TypedSpec,
    integer,
    internal,
    nested,
    number,
    option,
    required,
    text,
    vector,
)


@dataclass(frozen=True)
class ExcitationSpec(TypedSpec):
    """``excitation:``: per axis a level uniform in [-amplitude, amplitude] held for a time
    uniform in ``hold_s``, then the next (``type: square_wave``, the only one)."""

    amplitude: np.ndarray = option(vector(4, nonnegative=True), np.array([0.7, 0.7, 0.5, 1.0]))
    hold_s: np.ndarray = option(vector(2, positive=True), np.array([2.0, 5.0]))

    def check(self, key, ctx):
        if self.hold_s[0] > self.hold_s[1]:
            raise RecipeError(f"{key}.hold_s should be [shortest, longest] but is "
                              f"{self.hold_s.tolist()}")


@dataclass(frozen=True)
class NoiseSpec(Spec):
    """``noise:``: white measurement noise on the logged signals."""

    position_std_m: float = option(number(nonnegative=True), 0.0)
    yaw_std_rad: float = option(number(nonnegative=True), 0.0)
    velocity_std_mps: float = option(number(nonnegative=True), 0.02)
    yaw_rate_std_rps: float = option(number(nonnegative=True), 0.01)


def _excitation(value, key):
    if isinstance(value, dict) and value.get("type", "square_wave") != "square_wave":
        raise RecipeError(f"{key}.type should be square_wave but is {value.get('type')!r}")
    return ExcitationSpec.parse(value, key)


@dataclass(frozen=True)
class SimulateLogConfig(Spec):
    """The ``simulate_log`` section (see the module docstring)."""

    out: str = required(text())
    plant: Any = option(lambda v, k: v, {"type": "rigid_body", "interface": "velocity"})
    excitation: ExcitationSpec = option(_excitation, ExcitationSpec())
    duration_s: float = option(number(positive=True), 60.0)
    rate_hz: float = option(number(positive=True), 30.0)
    jitter: float = option(number(nonnegative=True), 0.1)
    noise: NoiseSpec = option(nested(NoiseSpec), NoiseSpec())
    seed: int = option(integer(minimum=0), 0)
    initial: Any = option(lambda v, k: v, {"eta": [0.0, 0.0, 5.0, 0.3]})
    dt: float = option(number(positive=True), 0.005)
    resolved_out: Path | None = internal()

    def check(self, key, ctx):
        plant = parse_plant(self.plant, f"{key}.plant", ctx)
        if plant_level(plant) != "velocity":
            raise RecipeError(f"{key}.plant: a simulated log needs a velocity-level plant "
                              f"(model, or rigid_body with interface velocity) but "
                              f"'{plant.kind}' takes {plant_level(plant)} inputs")
        if getattr(plant, "sensors", None) is not None:
            raise RecipeError(f"{key}.plant.sensors: give the log's measurement noise as "
                              f"{key}.noise")
        if self.jitter >= 0.9:
            raise RecipeError(f"{key}.jitter = {self.jitter:g} should be below 0.9 (a relative "
                              "spread of the logging interval)")
        if self.duration_s * self.rate_hz < 20:
            raise RecipeError(f"{key}: duration_s * rate_hz should give at least 20 samples")
        initial = plant_initial(plant).parse(self.initial, f"{key}.initial", ctx)
        out = Path(self.out)
        base = getattr(ctx, "base_dir", None)
        if base is not None and not out.is_absolute():
            out = Path(base) / out
        return self.replace(plant=plant, initial=initial, resolved_out=out)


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
    tmp = target.with_name(f".{target.name}.tmp")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(to_csv_frame(d).to_csv(index=False, float_format="%.6f"))
        tmp.replace(target)                          # no partial log is ever left behind
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{target}: cannot write the simulated log ({exc.strerror})") from None
    return target
