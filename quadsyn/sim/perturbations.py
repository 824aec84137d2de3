"""Plant options that make a run disagree with the design: disturbance, wind, sensors, latency,
loop-period jitter and parameter mismatch; each off by default and parsed at load time.

Every plant spec of :mod:`quadsyn.sim.plants` inherits :class:`PlantOptions`. At validate time
:func:`realize` turns the options of one draw into what :func:`quadsyn.sim.closed_loop.simulate`
takes (an input disturbance and wind per integration step, a sensor, the sampling instants),
each element from its own child stream of the draw's :class:`numpy.random.SeedSequence` (see
:func:`quadsyn.sim.sweep.draw_seed`), so a draw is reproducible element by element.

- ``disturbance: identified`` — the first-order Gauss–Markov process of the model.yaml
  ``disturbance:`` block (eq. D1 of :mod:`quadsyn.identify.disturbance`) added to the plant's
  input; an axis fitted as white (``tau_c_s: null``) is white noise held per ``sample_step_s``.
- ``wind: {mean_mps, direction_deg, turbulence: dryden | none, sigma_mps, height_m}`` — a mean
  wind plus Dryden gusts (MIL-F-8785C; intensities from :func:`low_altitude_scales` unless
  ``sigma_mps`` is given), through the drag of the rigid-body plants.
- ``sensors: {position_std_m, yaw_std_rad, velocity_std_mps, yaw_rate_std_rps, estimator}``
  — white measurement noise, optionally a Kalman filter (:mod:`quadsyn.sim.sensors`).
- ``sensing: identified`` — the model.yaml ``sensing:`` block (``identify.disturbance:
  spectral``): white position noise plus a Gauss–Markov-rate drift, white velocity noise, on
  the controller's view (:class:`quadsyn.sim.sensors.DriftingSensor`); metrics then also score
  the pose the controller saw (``logged_*``), what a flight log records.
- ``latency_s`` — added to every input delay of the plant.
- ``period_jitter`` — relative standard deviation of the control interval.
- ``mismatch: {mass, inertia, drag, delay}`` — factors (a number, or ``[low, high]`` drawn
  uniformly per draw) on the plant, or ``{from: stderr, scale}``: the identified model's
  parameters and delays drawn from N(value, (scale * stderr)^2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import check_keys, short
from ..errors import RecipeError
from ..spec import Spec, TypedSpec, choice, described, nested, number, option, optional, vector
from .disturbances import dryden, gauss_markov, low_altitude_scales

STREAMS = ("mismatch", "disturbance", "wind", "sensors", "jitter", "sensing")   # append only
MISMATCH_FACTORS = ("mass", "inertia", "drag", "delay")


@dataclass(frozen=True)
class WindSpec(Spec):
    """``wind:``: ``mean_mps`` (one speed along ``direction_deg``, or a world vector of 3)."""

    mean_mps: np.ndarray = option(vector(), np.zeros(1),
                                  doc="mean wind: one speed along direction_deg, or a world vector "
                                      "of 3", unit="m/s")
    direction_deg: float = option(number(), 0.0,
                                  doc="direction the mean wind blows to, from x", unit="deg")
    turbulence: str = option(choice("dryden", "none"), "dryden", doc="Dryden gusts or none")
    sigma_mps: np.ndarray | None = option(optional(vector(nonnegative=True)), None,
                                          doc="gust intensities (along, across, vertical; one for "
                                              "all; null: from height)", unit="m/s")
    height_m: float = option(number(positive=True), 5.0,
                             doc="height for the low-altitude gust scales", unit="m")

    def check(self, key, ctx):
        if self.mean_mps.shape[0] not in (1, 3):
            raise RecipeError(f"{key}.mean_mps has {self.mean_mps.shape[0]} values but should "
                              "have 1 (a speed along direction_deg) or 3 (a world vector)")
        if self.sigma_mps is not None and self.sigma_mps.shape[0] not in (1, 3):
            raise RecipeError(f"{key}.sigma_mps has {self.sigma_mps.shape[0]} values but should "
                              "have 1 or 3 (along, across, vertical)")

    @property
    def mean(self) -> np.ndarray:
        if self.mean_mps.shape[0] == 3:
            return self.mean_mps.astype(float)
        a = np.deg2rad(self.direction_deg)
        return float(self.mean_mps[0]) * np.array([np.cos(a), np.sin(a), 0.0])

    def sample(self, n: int, dt: float, rng: np.random.Generator) -> np.ndarray:
        """(n, 3) world wind: the mean plus Dryden gusts along and across it."""
        mean = self.mean
        if self.turbulence == "none":
            return np.tile(mean, (n, 1))
        speed = float(np.linalg.norm(mean[:2]))
        sigma, length = low_altitude_scales(self.height_m, max(speed, 0.1))
        if self.sigma_mps is not None:
            sigma = np.broadcast_to(self.sigma_mps, (3,)).astype(float)
        heading = float(np.arctan2(mean[1], mean[0])) if speed > 0 else 0.0
        return mean + dryden(n, dt, max(speed, 1.0), sigma, length, rng, heading)


@dataclass(frozen=True)
class SensorsSpec(Spec):
    """``sensors:``: white noise on the controller's view, optionally Kalman-filtered."""

    position_std_m: float = option(number(nonnegative=True), 0.0,
                                   doc="white noise on x, y, z (standard deviation)", unit="m")
    yaw_std_rad: float = option(number(nonnegative=True), 0.0,
                                doc="white noise on psi (standard deviation)", unit="rad")
    velocity_std_mps: float = option(number(nonnegative=True), 0.0,
                                     doc="white noise on the body velocity (standard "
                                         "deviation)", unit="m/s")
    yaw_rate_std_rps: float | None = option(optional(number(nonnegative=True)), None,
                                            doc="white noise on omega (null: none)", unit="rad/s")
    estimator: str = option(choice("none", "kalman"), "none",
                            doc="Kalman-filter the noisy measurements, or not")
    accel_std: float = option(number(positive=True), 1.0,
                              doc="kalman: process noise (acceleration standard "
                                  "deviation)", unit="m/s^2")

    def make(self, period: float, rng: np.random.Generator):
        from .sensors import KalmanEstimator, NoisySensor
        noisy = NoisySensor(self.position_std_m, self.yaw_std_rad, self.velocity_std_mps, rng,
                            self.yaw_rate_std_rps)
        if self.estimator == "none":
            return noisy
        kf = KalmanEstimator(period, self.position_std_m, self.yaw_std_rad,
                             self.velocity_std_mps, self.accel_std, self.yaw_rate_std_rps)
        return _Chain(noisy, kf)


class _Chain:
    """Measurement noise, then the estimator."""

    def __init__(self, noisy, estimator):
        self.noisy, self.estimator = noisy, estimator

    def reset(self):
        self.estimator.reset()

    def __call__(self, y):
        return self.estimator(self.noisy(y))


@dataclass(frozen=True)
class Mismatch:
    """Factors (fixed, or (low, high) drawn uniformly) or ``from_stderr`` with a ``scale``."""

    factors: dict
    from_stderr: bool = False
    scale: float = 1.0

    def draw(self, rng: np.random.Generator) -> dict:
        """{factor name: value} for this draw (1.0 for those not given)."""
        out = {}
        for name in MISMATCH_FACTORS:               # a fixed order: draws do not depend on keys
            f = self.factors.get(name, 1.0)
            out[name] = float(rng.uniform(*f)) if isinstance(f, tuple) else float(f)
        return out


@described('mapping', 'keys among from, scale, mass, inertia, drag, delay')
def parse_mismatch(value, key) -> Mismatch:
    """``{mass, inertia, drag, delay}`` factors or ``{from: stderr, scale}``."""
    m = check_keys(value, key, ("from", "scale", *MISMATCH_FACTORS))
    if "from" in m:
        if m["from"] != "stderr":
            raise RecipeError(f"{key}.from should be 'stderr' but is {short(m['from'])}")
        other = [k for k in m if k not in ("from", "scale")]
        if other:
            raise RecipeError(f"{key}: give from: stderr or factors, not both ('{other[0]}')")
        return Mismatch({}, True, number(positive=True)(m.get("scale", 1.0), f"{key}.scale"))
    if "scale" in m:
        raise RecipeError(f"{key}.scale applies to from: stderr only")
    factors = {}
    for name, v in m.items():
        k = f"{key}.{name}"
        if isinstance(v, list):
            lo, hi = vector(2, positive=True)(v, k)
            if lo > hi:
                raise RecipeError(f"{k} should be [low, high] with low <= high but is {v}")
            factors[name] = (float(lo), float(hi))
        else:                                    # delays may be zeroed (a delay-free plant)
            factors[name] = number(positive=name != "delay", nonnegative=True)(v, k)
    return Mismatch(factors)


@dataclass(frozen=True)
class PlantOptions(TypedSpec):
    """The options every plant takes (see the module docstring); all off by default."""

    disturbance: str = option(choice("none", "identified"), "none",
                              doc="add the model.yaml's identified input disturbance")
    sensing: str = option(choice("none", "identified"), "none",
                          doc="add the model.yaml's identified sensing errors to the controller's "
                              "view")
    wind: WindSpec | None = option(nested(WindSpec), None,
                                   doc="mean wind and gusts, through the plant's drag")
    sensors: SensorsSpec | None = option(nested(SensorsSpec), None,
                                         doc="white measurement noise, optionally Kalman-filtered")
    latency_s: float = option(number(nonnegative=True), 0.0,
                              doc="added to every input delay of the plant", unit="s")
    period_jitter: float = option(number(nonnegative=True), 0.0,
                                  doc="relative standard deviation of the control interval (below "
                                      "0.3)")
    mismatch: Mismatch | None = option(parse_mismatch, None,
                                       doc="factors {mass, inertia, drag, delay} (a number or "
                                           "[low, high]) or {from: stderr, scale}")

    def check_options(self, key: str, *, takes_wind: bool, velocity_view: bool,
                      stderr: bool = False, factors=MISMATCH_FACTORS) -> None:
        """Refuse options this plant cannot honour, naming the key."""
        if self.wind is not None and not takes_wind:
            raise RecipeError(f"{key}.wind: plant '{self.kind}' has no drag for wind to act "
                              "through (use plant rigid_body with interface velocity or "
                              "thrust_attitude)")
        if self.sensors is not None and not velocity_view:
            raise RecipeError(f"{key}.sensors: sensor noise is modelled on the velocity-level "
                              f"view (pose and body velocity); plant '{self.kind}' is not one")
        if self.sensing == "identified" and not velocity_view:
            raise RecipeError(f"{key}.sensing: the identified sensing errors act on the "
                              f"velocity-level view; plant '{self.kind}' is not one")
        if self.sensing == "identified" and self.sensors is not None:
            raise RecipeError(f"{key}: give sensors (stated noise) or sensing: identified "
                              "(the model.yaml sensing block), not both")
        if self.disturbance == "identified" and not velocity_view:
            raise RecipeError(f"{key}.disturbance: the identified disturbance acts at a velocity "
                              f"model's input; plant '{self.kind}' takes other inputs")
        if self.period_jitter >= 0.3:
            raise RecipeError(f"{key}.period_jitter = {self.period_jitter:g} should be a "
                              "relative standard deviation below 0.3")
        if self.mismatch is not None:
            if self.mismatch.from_stderr and not stderr:
                raise RecipeError(f"{key}.mismatch: from: stderr needs an identified model "
                                  "(plant model)")
            for name in self.mismatch.factors:
                if name not in factors:
                    raise RecipeError(f"{key}.mismatch.{name}: plant '{self.kind}' has no "
                                      f"{name} to scale (it takes {', '.join(factors)})")


def disturbance_samples(block: dict, n: int, dt: float, rng: np.random.Generator,
                        axes=("u_l", "u_m", "u_n", "omega"), key: str = "disturbance"):
    """(n, 4) input disturbance on the integration grid from a model.yaml ``disturbance:`` block.

    An axis with ``components`` (``identify.disturbance: spectral``) is the sum of its exact
    Gauss–Markov processes (eq. S1 of :mod:`quadsyn.identify.spectral`); an axis with a
    ``sigma`` and a correlation time is one such process (eq. D1); an axis fitted as white at
    the log's rate is white noise of its sigma held per ``sample_step_s``.
    """
    try:
        h = float(block.get("sample_step_s") or dt)
        spec = [block["axes"][a] for a in axes]
        if all("density" in s for s in spec):
            return _band_disturbance(spec, n, dt, h, rng, key,
                                     int(block.get("flights", 1)))
        comps = [[(float(c["sigma"]), float(c["tau_c_s"])) for c in s["components"]]
                 if "components" in s else [(float(s["sigma"]), s.get("tau_c_s"))]
                 for s in spec]
    except (KeyError, TypeError, ValueError, AttributeError):
        raise RecipeError(f"{key}: the model's disturbance block should give axes "
                          f"{', '.join(axes)} with sigma and tau_c_s (or frequency_hz and "
                          "density)") from None
    for c in comps:
        if not all(np.isfinite(sg) and sg >= 0 and (tau is None or (np.isfinite(float(tau))
                   and float(tau) > 0)) for sg, tau in c):
            raise RecipeError(f"{key}: the model's disturbance block should give finite, "
                              "non-negative sigma and positive tau_c_s")
    out = np.zeros((n, len(axes)))
    gen = rng.spawn(len(axes))
    for j, cs in enumerate(comps):
        for sigma, tau in cs:
            if tau:
                out[:, j] += gauss_markov(n, dt, sigma, float(tau), gen[j])[:, 0]
            else:
                hold = max(1, int(round(h / dt)))           # white at the log's sample rate
                w = sigma * gen[j].standard_normal(n // hold + 1)
                out[:, j] += np.repeat(w, hold)[:n]
    return out


def _band_disturbance(spec, n: int, dt: float, h: float, rng, key: str,
                      flights: int = 1) -> np.ndarray:
    """The band-density disturbance (``identify.disturbance: spectral``): per axis a record
    synthesized at the log's step ``h`` and held per step onto the integration grid, its power
    scaled by the draw's flight factor (one z shared by the axes: one flight)."""
    from ..identify.spectral import flight_factor, flight_z, synthesize
    cf = [(np.asarray(s["frequency_hz"], float), np.asarray(s["density"], float),
           float(s.get("flight_log_std", 0.0))) for s in spec]
    for f, d, ls in cf:
        if (f.ndim != 1 or f.shape != d.shape or f.shape[0] < 1 or not np.all(np.isfinite(f))
                or not np.all(np.isfinite(d)) or np.any(f <= 0) or np.any(np.diff(f) <= 0)
                or np.any(d < 0) or not (np.isfinite(ls) and 0 <= ls <= 5)):
            raise RecipeError(f"{key}: the model's disturbance block should give increasing "
                              "positive frequency_hz, as many non-negative densities and "
                              "flight_log_std in [0, 5]")
    gen = rng.spawn(len(spec) + 1)
    z = flight_z(flights, gen[-1])
    hold = max(1, int(round(h / dt)))
    m = n // hold + 2
    out = np.zeros((n, len(spec)))
    for j, (f, d, ls) in enumerate(cf):
        x = synthesize(f, d * flight_factor(ls, z), m, h, gen[j])
        out[:, j] = np.repeat(x, hold)[:n]
    return out


@dataclass
class Realization:
    """What one draw adds to a closed-loop run (arguments of ``simulate``)."""

    input_disturbance: np.ndarray | None = None
    wind: np.ndarray | None = None
    sensor: object = None
    samples: np.ndarray | None = None
    factors: dict | None = None


def streams(seq: np.random.SeedSequence) -> dict:
    """One generator per element (``STREAMS``), children of the draw's seed sequence."""
    return {name: np.random.default_rng(s) for name, s in zip(STREAMS, seq.spawn(len(STREAMS)))}


def realize(options: PlantOptions, rngs: dict, n_steps: int, dt: float, period: float,
            duration_s: float, disturbance_block: dict | None = None,
            sensing_block: dict | None = None) -> Realization:
    """The draw's disturbance, wind, sensor and sampling instants (``None`` where off)."""
    from .closed_loop import sample_times
    r = Realization()
    if options.disturbance == "identified":
        r.input_disturbance = disturbance_samples(disturbance_block or {}, n_steps, dt,
                                                  rngs["disturbance"])
    if options.wind is not None:
        r.wind = options.wind.sample(n_steps, dt, rngs["wind"])
    if options.sensors is not None:
        r.sensor = options.sensors.make(period, rngs["sensors"])
    if options.sensing == "identified":
        from .sensors import DriftingSensor
        try:
            r.sensor = DriftingSensor(sensing_block or {}, period, rngs["sensing"])
        except (KeyError, TypeError, ValueError, AttributeError):
            raise RecipeError("plant.sensing: identified, but the model.yaml sensing block "
                              "should give position.{x,y,z,psi}.{white_std, drift_rate} and "
                              "velocity_std (identify with disturbance: spectral)") from None
    if options.period_jitter > 0:
        r.samples = sample_times(period, n_steps * dt, options.period_jitter, rngs["jitter"])
    return r
