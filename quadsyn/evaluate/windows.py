"""Evaluation windows defined by the reference: transient and steady state of each segment.

A reference that is piecewise constant (``setpoint``, ``steps``: its rate is zero everywhere) is
cut into segments at each change of the set point; any other reference (Lissajous, figure
eight, CSV) is one segment. Each segment has

- a *settling time*, measured from the segment's start: the first time after which the error
  stays inside the band ``max(SETTLE_FRACTION * change, SETTLE_FLOOR)``, where ``change`` is the
  size of the reference change that opens the segment (for the first segment, the initial error)
  and the error is the position error norm (the yaw error in a scenario whose position reference
  never moves and starts on the plant while the yaw does not); ``None`` when the error is outside
  the band at the end (a disturbance that opens a steady offset never settles);
- a *steady window*: for a single-segment reference, from the scenario's ``steady_after_s`` to
  the end; for a segmented one, the last two thirds of each segment (its first third is its
  transient), so a later set-point change never counts as a steady-state error.

The steady-window metrics (RMSE and maximum error per axis) are what the validation report ranks
controllers by; the transient ones (RMSE over the transient windows, settling time, overshoot)
are shown beside them, never mixed in.
"""

from __future__ import annotations

import numpy as np

AXES = ("x", "y", "z", "psi")
SETTLE_FRACTION = 0.05       # of the reference change
SETTLE_FLOOR = (1e-3, 1e-3)  # [m] for the position norm, [rad] for yaw: a band never below this
STEADY_SEGMENT_FRACTION = 1.0 / 3.0   # the first third of a set-point segment is its transient
JUMP_TOL = 1e-9


def segments(t: np.ndarray, ref: np.ndarray, ref_rate: np.ndarray) -> list[int]:
    """Start indices of the reference's segments (always starting with 0)."""
    if ref.shape[0] < 2 or np.any(np.abs(ref_rate) > 0):
        return [0]
    jumps = np.flatnonzero(np.any(np.abs(np.diff(ref, axis=0)) > JUMP_TOL, axis=1)) + 1
    if jumps.size > max(1, ref.shape[0] // 20):      # moves almost every sample: not set points
        return [0]
    return [0, *(int(j) for j in jumps)]


def settling_time(t: np.ndarray, err: np.ndarray, change: float,
                  floor: float = SETTLE_FLOOR[0]) -> float | None:
    """Time from ``t[0]`` after which ``err`` stays below ``max(5 % of change, floor)``.

    0 when the error is inside the band from the start; None when it is outside at the end (or
    not finite).
    """
    band = max(SETTLE_FRACTION * abs(float(change)), floor)
    above = np.flatnonzero(~(np.abs(err) < band))
    if above.size == 0:
        return 0.0
    if above[-1] == len(t) - 1:
        return None
    return float(t[above[-1] + 1] - t[0])


def _per_axis(fn, e: np.ndarray, pos: np.ndarray) -> dict | None:
    if e.shape[0] == 0:
        return None
    with np.errstate(invalid="ignore"):
        return {**{a: float(v) for a, v in zip(AXES, fn(e))},
                "position": float(fn(pos[:, None])[0])}


def _rms(a):
    return np.sqrt(np.mean(a ** 2, axis=0))


def _maxabs(a):
    return np.abs(a).max(axis=0)


def window_metrics(result, steady_after_s: float) -> dict:
    """The ``windows`` block of a run's metrics: segments, steady and transient figures.

    Returns
    -------
    dict with ``kind`` (``single`` or ``segments``), ``settle_band`` (the rule, stated),
    ``segments`` (per segment: ``t_start``, ``t_end``, ``change``, ``settling_time_s``,
    ``steady_from_s``, ``overshoot``), ``steady_rmse``,
    ``steady_max_abs_error``, ``transient_rmse``, ``transient_max_abs_error`` (per axis and
    position; errors in m and rad) and ``settling_time_s`` (the longest over the segments, None
    if one never settles).
    """
    t, e = result.t, result.error
    pos = np.linalg.norm(e[:, :3], axis=1)
    starts = segments(t, result.ref, result.ref_rate)
    ends = [*starts[1:], len(t)]
    moves = np.ptp(result.ref[:, :3], axis=0).max() > JUMP_TOL if len(t) else False
    # a yaw-only scenario: the position reference stays put and the run starts on it, off in yaw
    yaw_only = bool(not moves and pos[0] <= 1e-9 and abs(e[0, 3]) > 1e-9) if len(t) else False
    err = np.abs(e[:, 3]) if yaw_only else pos
    floor = SETTLE_FLOOR[1] if yaw_only else SETTLE_FLOOR[0]
    steady = np.zeros(len(t), bool)
    segs, settles = [], []
    for k, (i0, i1) in enumerate(zip(starts, ends)):
        if k == 0:
            change = float(err[0])
        else:
            d = result.ref[i0] - result.ref[i0 - 1]
            change = float(abs(d[3]) if yaw_only else np.linalg.norm(d[:3]))
        ts = settling_time(t[i0:i1], err[i0:i1], change, floor)
        t_end = float(t[i1 - 1]) if i1 - 1 < len(t) else float(t[-1])
        if len(starts) == 1:
            steady_from = float(steady_after_s)
        else:
            steady_from = float(t[i0] + STEADY_SEGMENT_FRACTION * (t_end - t[i0]))
        steady[i0:i1] = t[i0:i1] >= steady_from - 1e-12
        over = float(np.max(err[i0:i1]) - change) if k > 0 else None
        segs.append({"t_start": float(t[i0]), "t_end": t_end, "change": change,
                     "settling_time_s": ts, "steady_from_s": steady_from,
                     "overshoot": None if over is None else max(over, 0.0)})
        settles.append(ts)
    return {
        "kind": "single" if len(starts) == 1 else "segments",
        "error": "yaw" if yaw_only else "position",
        "settle_band": {"fraction": SETTLE_FRACTION, "floor": floor},
        "segments": segs,
        "settling_time_s": None if any(s is None for s in settles) else max(settles),
        "steady_rmse": _per_axis(_rms, e[steady], pos[steady]),
        "steady_max_abs_error": _per_axis(_maxabs, e[steady], pos[steady]),
        "transient_rmse": _per_axis(_rms, e[~steady], pos[~steady]),
        "transient_max_abs_error": _per_axis(_maxabs, e[~steady], pos[~steady]),
    }


def control_period(result, artifact: dict) -> dict:
    """The control period the artifact asks for and the one the run's control instants show [s]."""
    from ..controllers import REGISTRY
    req = REGISTRY[artifact["type"]].period(artifact)        # the family's period hook
    dt = np.diff(np.asarray(result.control_t, float))
    return {"requested": float(req),
            "actual": float(np.median(dt)) if dt.size else None}
