"""The RK4 pieces of one draw's whole run, computed before it flies.

:func:`quadsyn.sim.closed_loop.simulate` splits integration step k at every control instant
that falls inside it and, on each part, at every arrival of a delayed command
(:func:`quadsyn.sim.rk4.hold_pieces`). Where those splits fall depends on the control instants
and the delays only, never on the commands' values, so the whole run's pieces are known before
the first step: :func:`piece_schedule` computes them for one draw with the same comparisons,
the same tolerances and the same floating-point expressions as the one-at-a-time loop, in
vectorized numpy. The batched loop (:mod:`quadsyn.sim.batch_loop`) then walks the draws' pieces
side by side: piece j of every draw is one RK4 step of the whole batch, whatever the draws'
own control instants.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .rk4 import EPS_T


@dataclass
class Schedule:
    """One draw's pieces, in order.

    ``h`` (P,) piece lengths; ``idx`` (P, nu) the command each input sees on the piece (-1:
    the input applied before the first command); ``step`` (P,) the integration step the piece
    belongs to; ``ctrl`` (P,) the control sample computed just before the piece (-1: none);
    ``record`` (P,) True on the last piece of a step (the state after it is X[step + 1]);
    ``cmd_t`` (n_c,) the commands' time stamps; ``n_samples_by_step`` (n_steps,) how many
    commands have been sent by the end of each step's control loop.
    """

    h: np.ndarray
    idx: np.ndarray
    step: np.ndarray
    ctrl: np.ndarray
    record: np.ndarray
    cmd_t: np.ndarray
    n_samples_by_step: np.ndarray


def piece_schedule(samples: np.ndarray, delay: np.ndarray, n_steps: int, dt: float) -> Schedule:
    """The :class:`Schedule` of a run of ``n_steps`` steps of ``dt`` sampled at ``samples``
    with per-input delays ``delay`` (what ``simulate`` does with them, step by step)."""
    tol = 1e-9 * dt
    s = np.asarray(samples, float)
    delay = np.asarray(delay, float)
    t_k = np.arange(n_steps) * dt                          # t = k * dt
    ends = t_k + dt                                        # t + dt
    # sample m is processed in the first step whose loop condition s < t + dt - tol holds
    km = np.searchsorted(ends - tol, s, side="right")
    keep = km < n_steps
    s, km = s[keep], km[keep]
    tkm = t_k[km]
    first = np.ones(s.shape[0], bool)
    first[1:] = km[1:] != km[:-1]
    adv = np.zeros(s.shape[0], bool)
    adv[first] = s[first] > tkm[first] + tol               # s > a + tol, a = t
    for m in np.flatnonzero(~first):                       # a later sample in the same step
        adv[m] = s[m] > _last_a(s, adv, tkm, m) + tol
        if not adv[m]:
            raise ValueError("two control samples within the time tolerance")
    cmd_t = np.where(np.abs(s - tkm) <= tol, tkm, s)       # ts = t if |s - t| <= tol else s
    # segments: each step from t, split at its advancing samples, to t + dt
    seg_step = np.concatenate([np.arange(n_steps), km[adv]])
    seg_a = np.concatenate([t_k, s[adv]])
    seg_ctrl = np.concatenate([np.full(n_steps, -1), np.flatnonzero(adv)])
    order = np.lexsort((seg_a, seg_step))
    seg_step, seg_a, seg_ctrl = seg_step[order], seg_a[order], seg_ctrl[order]
    seg_b = np.empty_like(seg_a)
    seg_b[:-1] = seg_a[1:]
    last_seg = np.ones(seg_a.shape[0], bool)
    last_seg[:-1] = seg_step[1:] != seg_step[:-1]
    seg_b[last_seg] = ends[seg_step[last_seg]]
    # a sample at a step's start (not advancing) is computed before that step's first piece
    first_seg = np.flatnonzero(np.concatenate([[True], seg_step[1:] != seg_step[:-1]]))
    for m in np.flatnonzero(~adv):
        seg_ctrl[first_seg[km[m]]] = m
    # cuts: both ends and every delayed arrival inside (hold_pieces' comparisons)
    n_seg = seg_a.shape[0]
    cut_seg, cut_val = [np.arange(n_seg), np.arange(n_seg)], [seg_a, seg_b]
    for d in np.unique(delay):
        lo = np.searchsorted(cmd_t, seg_a - d + EPS_T)
        hi = np.searchsorted(cmd_t, seg_b - d - EPS_T)
        cnt = np.maximum(hi - lo, 0)
        if cnt.sum() == 0:
            continue
        g = np.repeat(np.arange(n_seg), cnt)
        off = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        cut_seg.append(g)
        cut_val.append(cmd_t[lo[g] + off] + d)
    cg, cv = np.concatenate(cut_seg), np.concatenate(cut_val)
    order = np.lexsort((cv, cg))
    cg, cv = cg[order], cv[order]
    dup = np.zeros(cg.shape[0], bool)
    dup[1:] = (cg[1:] == cg[:-1]) & (cv[1:] == cv[:-1])     # np.unique within the segment
    cg, cv = cg[~dup], cv[~dup]
    pair = cg[1:] == cg[:-1]
    ps, pe, pg = cv[:-1][pair], cv[1:][pair], cg[:-1][pair]
    keep = pe - ps > EPS_T
    ps, pe, pg = ps[keep], pe[keep], pg[keep]
    mid = 0.5 * (ps + pe)
    idx = np.stack([np.searchsorted(cmd_t, mid - d + EPS_T, side="right") - 1 for d in delay],
                   axis=1)
    first_piece = np.ones(pg.shape[0], bool)
    first_piece[1:] = pg[1:] != pg[:-1]
    ctrl = np.where(first_piece, seg_ctrl[pg], -1)
    step = seg_step[pg]
    record = np.ones(pg.shape[0], bool)
    record[:-1] = step[1:] != step[:-1]
    n_by_step = np.searchsorted(km, np.arange(n_steps), side="right")
    return Schedule(pe - ps, idx.astype(np.int32), step.astype(np.int32),
                    ctrl.astype(np.int32), record, cmd_t, n_by_step)


def _last_a(s, adv, tkm, m):
    """``a`` when sample m is reached in the one-at-a-time loop: the last advancing sample of
    its step before it, else the step's start."""
    j = m - 1
    while j >= 0 and tkm[j] == tkm[m]:
        if adv[j]:
            return s[j]
        j -= 1
    return tkm[m]
