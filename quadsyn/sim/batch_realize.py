"""One realization per draw of a scenario's plant options, made for a batch at once.

:func:`realize_batch` is :func:`quadsyn.sim.perturbations.realize` for many draws: each draw's
random numbers come from its own streams, taken in the same order and sizes as there, so a
draw's disturbance, wind, sensor noise and control instants are its one-at-a-time ones. What
costs time one draw at a time is done for the batch: the Dryden filters' recursion runs once
over all draws (a draw's gusts equal the one-draw recursion's to rounding), and the sensor
noise of every control call is drawn up front (:func:`quadsyn.sim.batch_sensors.sensor_noise`).
Options without a batched form (``sensing: identified``) raise ValueError: the caller flies
those draws one at a time.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from .batch_sensors import batch_sensor, sensor_noise
from .closed_loop import sample_times
from .disturbances import discretize_noise, dryden_filters, low_altitude_scales
from .perturbations import disturbance_samples


def _filters_batch(A, B, C, n: int, dt: float, rngs: list) -> np.ndarray:
    """(n_draws, n): :func:`quadsyn.sim.disturbances.simulate_filter`'s output for each
    draw's generator, the recursion run once for all."""
    A, B, C = (np.atleast_2d(np.asarray(m, float)) for m in (A, B, C))
    Ad, Qd = discretize_noise(A, B, dt)
    P = solve_continuous_lyapunov(A, -B @ B.T)
    Lq = np.linalg.cholesky(Qd + 1e-300 * np.eye(len(Qd)))
    Lp = np.linalg.cholesky(0.5 * (P + P.T))
    na = A.shape[0]
    X = np.empty((n, na, len(rngs)))
    W = np.empty((n - 1, na, len(rngs)))
    for b, rng in enumerate(rngs):
        X[0, :, b] = Lp @ rng.standard_normal(na)
        W[:, :, b] = rng.standard_normal((n - 1, na)) @ Lq.T
    for k in range(n - 1):
        X[k + 1] = Ad @ X[k] + W[k]                   # x+ = Ad x + w, w ~ N(0, Qd)
    return np.einsum("j,kjb->bk", C[0], X)


def wind_batch(spec, n: int, dt: float, rngs: list) -> np.ndarray:
    """(n_draws, n, 3): :meth:`quadsyn.sim.perturbations.WindSpec.sample` for each draw."""
    mean = spec.mean
    if spec.turbulence == "none":
        return np.broadcast_to(mean, (len(rngs), n, 3)).copy()
    speed = float(np.linalg.norm(mean[:2]))
    sigma, length = low_altitude_scales(spec.height_m, max(speed, 0.1))
    if spec.sigma_mps is not None:
        sigma = np.broadcast_to(spec.sigma_mps, (3,)).astype(float)
    heading = float(np.arctan2(mean[1], mean[0])) if speed > 0 else 0.0
    g = np.stack([_filters_batch(A, B, C, n, dt, rngs)
                  for A, B, C in dryden_filters(max(speed, 1.0), sigma, length)], axis=2)
    c, s = np.cos(heading), np.sin(heading)
    gust = np.stack([c * g[..., 0] - s * g[..., 1], s * g[..., 0] + c * g[..., 1], g[..., 2]],
                    axis=2)
    return mean + gust


def realize_batch(options, rngs: list, n_steps: int, dt: float, period: float,
                  duration_s: float, disturbance_block: dict | None = None) -> dict:
    """The draws' realizations: ``{input_disturbance, wind, sensor, samples}`` (arrays over
    draws, None where off; ``samples`` a list, None entries for an unjittered loop)."""
    if options.sensing == "identified":
        raise ValueError("sensing: identified has no batched form")
    out = {"input_disturbance": None, "wind": None, "sensor": None}
    if options.disturbance == "identified":
        out["input_disturbance"] = np.stack([
            disturbance_samples(disturbance_block or {}, n_steps, dt, r["disturbance"])
            for r in rngs])
    if options.wind is not None:
        out["wind"] = wind_batch(options.wind, n_steps, dt, [r["wind"] for r in rngs])
    if options.period_jitter > 0:
        samples = [sample_times(period, n_steps * dt, options.period_jitter, r["jitter"])
                   for r in rngs]
    else:
        samples = [None] * len(rngs)
    out["samples"] = samples
    if options.sensors is not None:
        n_calls = max(sample_times(period, n_steps * dt).shape[0] if s is None else s.shape[0]
                      for s in samples)
        noise = np.stack([sensor_noise(r["sensors"], n_calls) for r in rngs])
        one = [options.sensors.make(period, r["sensors"]) for r in rngs[:1]]
        out["sensor"] = batch_sensor(one * len(rngs), noise)
    return out
