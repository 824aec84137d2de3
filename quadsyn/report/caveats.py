"""What a ranking hides: the flags beside a scenario's verdict, each computed, each with its number.

A verdict ranks on one criterion. Before a controller is chosen for a first flight, an engineer
also asks whether the winner

* has a worse transient than the next best (transient RMSE of position above
  :data:`TRANSIENT_WORSE` times the next best's);
* chatters (its command's total variation per second above :data:`CHATTER_MULTIPLE` times the
  next best's, on the same inputs);
* tilts more than the next best (maximum tilt above :data:`TILT_MORE` times the next best's
  and above :data:`TILT_FLOOR_DEG`);
* computes within its period (p95 and maximum step time against the control period, for every
  controller);
* was compared under the same constraints (input bounds, rate bounds, state bounds such as a tilt
  limit, stated side by side when they differ);
* settled before its steady window opened (a window that opens on a transient scores it);
* was flown only on its design model (a recipe whose every scenario flies ``plant: model``
  without a logged flight to compare with);
* was commanded beyond the range the model was identified on (extrapolation).
"""

from __future__ import annotations

import math

import numpy as np

from . import verdict

TRANSIENT_WORSE = 1.2     # winner's transient RMSE above this multiple of the next best's
CHATTER_MULTIPLE = 3.0    # winner's total variation per second above this multiple
TILT_MORE = 1.1           # winner's maximum tilt above this multiple of the next best's ...
TILT_FLOOR_DEG = 1.0      # ... and above 1 deg (a level flight's tilt is no caveat)


def _tv(m: dict) -> tuple[frozenset, float] | None:
    tv = (m.get("chattering") or {}).get("total_variation_per_s")
    if not tv:
        return None
    return frozenset(tv), float(sum(tv.values()))


def _bounds_text(c) -> str:
    parts = []
    for name in ("u_min", "u_max", "du_max"):
        v = getattr(c, name, None)
        if v is not None:
            parts.append(f"{name} [{', '.join(f'{x:.3g}' for x in np.ravel(v))}]")
    for state, (lo, hi) in sorted((getattr(c, "state_bounds", None) or {}).items()):
        deg = state in ("alpha", "beta", "phi", "theta")
        f = math.degrees if deg else float
        parts.append(f"{state} in [{f(lo):.3g}, {f(hi):.3g}]{' deg' if deg else ''}")
    return "; ".join(parts) or "no stated bounds"


def constraint_caveat(names: list[str], constraints: dict) -> str | None:
    """The sentence when the scenario's controllers state different bounds, else None."""
    texts = {n: _bounds_text(constraints[n]) for n in names if n in constraints}
    if len(set(texts.values())) <= 1:
        return None
    return ("compared under unequal constraints: "
            + " | ".join(f"{n}: {t}" for n, t in texts.items()))


def _closed_form(m: dict) -> bool:
    d = m.get("diagnostics") or {}
    return d.get("status_closed_form_steps", 0) == d.get("control_steps", -1)


def step_time_caveats(controllers: dict) -> list[str]:
    """Every controller whose step time exceeds its control period: at p95 (it cannot run in
    real time), or at its maximum for a controller that solves something each step (not every
    step ``closed_form``: the worst step of a closed-form law on a busy machine is the
    machine's, not the law's)."""
    out = []
    for n, m in controllers.items():
        st, period = m.get("step_time_ms") or {}, (m.get("control_period_s") or {})
        per = period.get("requested")
        if per is None or st.get("max") is None:
            continue
        ms = 1e3 * per
        head = (f"{n}'s step takes up to {st['max']:.3g} ms (p95 {st['p95']:.3g} ms, measured "
                f"on this machine) against its {ms:.3g} ms period")
        if st["p95"] > ms:
            out.append(head + ": it cannot run in real time")
        elif st["max"] > ms and not _closed_form(m):
            out.append(head + ": its worst steps overrun")
    return out


def caveats(entry: dict, key: str, constraints: dict, design_only: bool) -> list[str]:
    """The flags of one scenario (``entry`` of metrics.json ``scenarios``) ranked by ``key``:
    the winner against the next best, then those of every controller."""
    cs = entry["controllers"]
    ranked = [n for n, _ in verdict.ranking(cs, key)]
    best = cs[ranked[0]]
    out = []
    if len(ranked) > 1:
        nxt_name = ranked[1]
        nxt = cs[nxt_name]
        a = verdict.value(best, "transient_rmse.position")
        b = verdict.value(nxt, "transient_rmse.position")
        if a is not None and b is not None and b > 0 and a > TRANSIENT_WORSE * b:
            out.append(f"{ranked[0]} has a worse transient than {nxt_name}: transient RMSE "
                       f"{a:.3g} m against {b:.3g} m ({a / b:.2g}×)")
        ta, tb = _tv(best), _tv(nxt)
        if ta and tb and ta[0] == tb[0] and tb[1] > 0 and ta[1] > CHATTER_MULTIPLE * tb[1]:
            out.append(f"{ranked[0]} chatters: its commands travel {ta[1]:.3g} per s against "
                       f"{tb[1]:.3g} for {nxt_name} ({ta[1] / tb[1]:.2g}×)")
    tilt = best.get("max_tilt_deg")
    other = cs[ranked[1]].get("max_tilt_deg") if len(ranked) > 1 else None
    if tilt is not None and tilt > TILT_FLOOR_DEG and (other is None or tilt > TILT_MORE * other):
        out.append(f"{ranked[0]} tilts up to {tilt:.3g} deg"
                   + (f" against {other:.3g} deg for {ranked[1]}" if other is not None else ""))
    steady = entry.get("steady_after_s")
    for n in ranked:
        settle = cs[n].get("settling_time_s")
        if steady is not None and settle is not None and settle > steady:
            out.append(f"{n} settles at {settle:.3g} s, after its steady window opened at "
                       f"{steady:.3g} s: its steady-state figures include its transient")
    out += step_time_caveats(cs)
    unequal = constraint_caveat(ranked, constraints)
    if unequal:
        out.append(unequal)
    for n in ranked:
        beyond = sorted((cs[n].get("extrapolation") or {}).items())
        if beyond:
            out.append(f"{n} commands beyond the range the model was identified on: "
                       + "; ".join(f"{axis} {r['flown'][0]:.3g} to {r['flown'][1]:.3g} "
                                   f"(identified {r['identified'][0]:.3g} to "
                                   f"{r['identified'][1]:.3g})" for axis, r in beyond)
                       + ": extrapolated")
    if design_only:
        out.append("flown only on the design model: validate on another plant (rigid_body, "
                   "mismatch, a replayed log) before trusting the ranking")
    return out
