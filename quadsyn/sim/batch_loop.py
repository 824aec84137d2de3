"""Closed loops of many draws flown side by side: one RK4 piece of every draw per numpy call.

:func:`simulate_batch` is :func:`quadsyn.sim.closed_loop.simulate` for a batch of draws of one
scenario x controller. Each draw keeps its own control instants (loop jitter), delays, wind,
input disturbance and sensor noise; its RK4 pieces are computed before it flies
(:func:`quadsyn.sim.batch_schedule.piece_schedule`), so piece j of every draw is advanced by one
vectorized RK4 step (its own length and held input), and the draws whose piece j starts at one
of their control instants run their sensor and control law first, as a subset. Nothing is
approximated: a draw's numbers are those of its one-at-a-time run up to rounding (see
``tests/stages/test_fly_batch.py``). A draw whose state turns non-finite is stopped at the end of
that step, as there.

``record="full"`` keeps every state on the grid (the SimResult of :func:`results`);
``record="pose"`` only the pose (x, y, z, psi), what a sweep's error metrics read, so a batch
of long flights stays small.
"""

from __future__ import annotations

import time

import numpy as np

from .batch_schedule import piece_schedule
from .closed_loop import sample_times
from .result import SimResult

POSE_COLS = (9, 10, 11, 5)          # x, y, z, psi of the rigid-body states


class BatchRun:
    """What :func:`simulate_batch` returns: per-draw traces and control records."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


def simulate_batch(plant, controller, reference, x0: np.ndarray, duration_s: float,
                   dt: float, samples: list, *, wind: np.ndarray | None = None,
                   input_disturbance: np.ndarray | None = None, sensor=None,
                   record: str = "full") -> BatchRun:
    """Fly ``controller`` (a :class:`~quadsyn.controllers.batch_baseline.BatchBaseline`) on
    ``plant`` (a :class:`~quadsyn.sim.batch_plant.BatchVelocityLoop`) for every draw.

    Parameters
    ----------
    plant, controller
        The batched plant and control law (one column / row per draw).
    reference
        The scenario's reference (shared by the draws).
    x0 : ndarray (B, nx)
        Initial states.
    duration_s, dt : float
        As in ``simulate``.
    samples : list of ndarray or None
        Each draw's control instants (None: every ``controller.period`` exactly).
    wind : ndarray (B, n_steps, 3), optional
        Each draw's world wind per integration step.
    input_disturbance : ndarray (B, n_steps, nu), optional
        Added to each draw's applied input per integration step.
    sensor : BatchSensor, optional
        Noise and estimator between ``plant.observe`` and the law.
    record : {'full', 'pose'}
        Keep every state, or the pose only.

    Returns
    -------
    BatchRun
        ``X`` (B, n_steps + 1, nx or 4), ``U`` (B, n_steps + 1, nu), ``cmd_t``, ``cmd_u``,
        ``seen`` (per draw, the control instants' records), ``step_time`` and ``t``.
    """
    n_steps = int(round(duration_s / dt))
    t_end = n_steps * dt
    B, nx = x0.shape
    nu = plant.nu
    scheds = [piece_schedule(sample_times(controller.period, t_end) if s is None else s,
                             plant.delay[b], n_steps, dt) for b, s in enumerate(samples)]
    n_c = np.array([sc.cmd_t.shape[0] for sc in scheds])
    P = max(sc.h.shape[0] for sc in scheds)
    h = np.zeros((P, B))
    idx = np.full((P, B, nu), -1, np.int32)
    step = np.zeros((P, B), np.int32)
    ctrl = np.full((P, B), -1, np.int32)
    rec = np.zeros((P, B), bool)
    for b, sc in enumerate(scheds):
        p = sc.h.shape[0]
        h[:p, b], idx[:p, b], step[:p, b], ctrl[:p, b], rec[:p, b] = (
            sc.h, sc.idx, sc.step, sc.ctrl, sc.record)
    n_pieces = np.array([sc.h.shape[0] for sc in scheds])
    cmd_t = np.full((B, n_c.max()), np.nan)
    for b, sc in enumerate(scheds):
        cmd_t[b, :n_c[b]] = sc.cmd_t
    cmd_u = np.zeros((B, n_c.max() + 1, nu))      # the last row: the input before the first
    before = np.zeros(nu)                         # command (u_hover of the velocity loop: 0)
    cmd_u[:, -1] = before
    cols = list(POSE_COLS) if record == "pose" else list(range(nx))
    X = np.full((B, n_steps + 1, len(cols)), np.nan)
    X[:, 0] = x0[:, cols]
    seen = np.full((B, n_c.max(), 4), np.nan) if sensor is not None else None
    step_time = np.zeros((B, n_c.max()))
    alive = np.ones(B, bool)
    died = np.full(B, n_steps)                     # the step after which a draw stopped
    x = np.ascontiguousarray(x0.T, float)         # (nx, B)
    ar = np.arange(B)
    ar_u = np.arange(nu)
    wind_t = None if wind is None else np.ascontiguousarray(wind.transpose(1, 2, 0))
    dist_t = None if input_disturbance is None else \
        np.ascontiguousarray(input_disturbance.transpose(1, 2, 0))
    # a command is needed from the first piece that applies it: the sensor and the law of
    # a control instant run then, for all instants pending, in as few calls as draws allow
    need = np.full((B, n_c.max() + 1), P, np.int64)
    for b, sc in enumerate(scheds):
        mx = sc.idx.max(axis=1)
        need[b, :n_c[b]] = np.searchsorted(mx, np.arange(n_c[b]), side="left")
    pending: list = []                                # (rows, m, y) in event order
    due = P

    def flush():
        merged, taken = [], np.zeros(B, bool)
        for rows, m, y in pending + [(None, None, None)]:
            if rows is None or taken[rows].any():      # a draw's instants stay in order
                if merged:
                    r = np.concatenate([g[0] for g in merged])
                    mm = np.concatenate([g[1] for g in merged])
                    yy = np.concatenate([g[2] for g in merged])
                    if sensor is not None:
                        yy = sensor(r, mm, yy)
                        seen[r, mm] = yy[:, :4]
                    tic = time.perf_counter()
                    cmd_u[r, mm] = controller.step(r, cmd_t[r, mm], yy, reference)
                    step_time[r, mm] = (time.perf_counter() - tic) / r.size
                merged, taken[:] = [], False
            if rows is not None:
                merged.append((rows, m, y))
                taken[rows] = True
        pending.clear()

    with np.errstate(all="ignore"):
        for j in range(P):
            c = ctrl[j]
            crow = np.flatnonzero(c >= 0)
            if crow.size:                                   # control instants: the view now
                m = c[crow]
                pending.append((crow, m, plant.observe(x[:, crow]).T))
                due = min(due, int(need[crow, m].min()))
            if due <= j:
                flush()
                due = P
            full = n_pieces[0] > j and bool(np.all(n_pieces > j))
            sel = None if full else np.flatnonzero(n_pieces > j)
            ij = idx[j] if full else idx[j, sel]
            rows = ar if full else sel
            u = cmd_u[rows[:, None], ij, ar_u].T            # (nu, n); -1: the row `before`
            k = step[j] if full else step[j, sel]
            if dist_t is not None:
                u = u + dist_t[k, :, rows].T
            w = None if wind_t is None else wind_t[k, :, rows].T
            plant.rk4(x, u, w, h[j] if full else h[j, sel], sel)
            r = rec[j] if full else rec[j, sel]
            if r.any():
                rr = rows[r]
                kk = k[r] + 1
                xr = x[:, rr]
                good = alive[rr]
                bad = good & ~np.all(np.isfinite(xr), axis=0)
                if bad.any():                               # diverged: stopped after step k
                    alive[rr[bad]] = False
                    died[rr[bad]] = kk[bad] - 1
                    good &= ~bad
                X[rr[good], kk[good]] = xr[cols][:, good].T
        flush()
    U = np.full((B, n_steps + 1, nu), np.nan)
    for b, sc in enumerate(scheds):
        n_by = sc.n_samples_by_step[:died[b] + 1] if died[b] < n_steps else \
            sc.n_samples_by_step
        u_k = np.where((n_by > 0)[:, None], cmd_u[b, np.maximum(n_by - 1, 0)], before)
        U[b, :u_k.shape[0]] = u_k
        U[b, -1] = U[b, -2] if n_steps else 0.0
    n_sent = np.array([sc.n_samples_by_step[min(died[b], n_steps - 1)]
                       for b, sc in enumerate(scheds)])
    return BatchRun(t=np.arange(n_steps + 1) * dt, X=X, U=U, cmd_t=cmd_t,
                    cmd_u=cmd_u[:, :-1], n_sent=n_sent, seen=seen, step_time=step_time,
                    record=record, alive=alive)


def results(run: BatchRun, plant, reference, diagnostics: dict) -> list[SimResult]:
    """One :class:`SimResult` per draw of ``run`` (``record="full"``: the states; ``"pose"``:
    X holds the pose columns only, named x, y, z, psi)."""
    p, dp, _ = reference.eval(run.t)
    out = []
    for b, pl in enumerate(plant.plants):
        n = run.n_sent[b]
        X = run.X[b]
        if run.record == "full":
            names, pose = tuple(pl.state_names), pl.pose(X)
        else:
            names, pose = ("x", "y", "z", "psi"), X
        out.append(SimResult(t=run.t, X=X, U=run.U[b], ref=p, ref_rate=dp, pose=pose,
                             state_names=names, input_names=tuple(pl.input_names),
                             control_t=run.cmd_t[b, :n], control_u=run.cmd_u[b, :n],
                             step_time_s=run.step_time[b, :n], diagnostics=[diagnostics] * n,
                             control_pose=None if run.seen is None else run.seen[b, :n]))
    return out
