"""The band of simulated error traces and spectra a replay's flight is drawn against.

Each draw of a ``compare: flown`` scenario returns its error trace (reference minus the pose
the controller saw, what a log records) on the uniform grid ``TRACE_STEP_S``; the sweep keeps,
per controller, the pointwise p5 / p50 / p95 of those traces and, per log-spaced band, the
p5 / p50 / p95 of each draw's one-sided error density over the steady window (periodogram,
G = 2 h mean I, as :mod:`quadsyn.identify.spectral`). The logged flight's own error gets the
same trace and density, so the report can draw one over the other.
"""

from __future__ import annotations

import numpy as np

from ..identify.spectral import band_edges, residual_density

TRACE_STEP_S = 0.1          # the band's time grid (10 Hz: the figure's resolution)
SPECTRUM_STEP_S = 1 / 30    # the spectra's grid (a flight loop's rate)
AXES = ("x", "y", "z", "psi")


def grid(duration_s: float, step: float) -> np.ndarray:
    return np.arange(0.0, duration_s - 1e-9, step)


def resample(t: np.ndarray, e: np.ndarray, tg: np.ndarray) -> np.ndarray:
    """An error trace (n, 4) at times t onto the grid tg (linear; held past the ends)."""
    return np.column_stack([np.interp(tg, t, e[:, j]) for j in range(e.shape[1])])


def spectrum(e: np.ndarray, h: float, edges: np.ndarray) -> np.ndarray:
    """(bands, 4) one-sided density per band of each axis' error (steady window given)."""
    return np.column_stack([residual_density([e[:, j]], h, edges)[1] for j in range(4)])


def edges_for(duration_s: float, steady_after_s: float) -> np.ndarray:
    return band_edges(1.0 / max(duration_s - steady_after_s, 1.0), 0.5 / SPECTRUM_STEP_S)


def draw_record(t, e, duration_s: float, steady_after_s: float) -> dict:
    """What a draw sends back: its error on the trace grid and its steady-window spectrum."""
    tg = grid(duration_s, SPECTRUM_STEP_S)
    eg = resample(t, e, tg)
    steady = eg[tg >= steady_after_s]
    return {"trace": resample(t, e, grid(duration_s, TRACE_STEP_S)).astype(np.float32),
            "spectrum": spectrum(steady, SPECTRUM_STEP_S, edges_for(duration_s,
                                                                   steady_after_s))}


def summarize_band(records: list[dict], duration_s: float, steady_after_s: float) -> dict:
    """Pointwise p5 / p50 / p95 of the draws' traces and band spectra (lists for JSON)."""
    T = np.stack([r["trace"] for r in records]).astype(float)
    S = np.stack([r["spectrum"] for r in records])
    edges = edges_for(duration_s, steady_after_s)
    centre = np.sqrt(edges[:-1] * edges[1:])[:S.shape[1]]
    q = (5, 50, 95)
    return {"draws": len(records), "trace_step_s": TRACE_STEP_S,
            "trace": {f"p{p}": np.percentile(T, p, axis=0).tolist() for p in q},
            "frequency_hz": centre.tolist(),
            "spectrum": {f"p{p}": np.percentile(S, p, axis=0).tolist() for p in q}}
