"""The per-scenario figures of the validation report, drawn from traces and metrics alone.

Every figure takes the traces of one scenario (``{controller: DataFrame}`` with the columns of
:meth:`quadsyn.sim.result.SimResult.to_dataframe`, so a page rebuilt from ``traces/*.csv`` is
the page the stage wrote), the controllers' stated constraints (the family contract) and the
run metrics. Colours and line styles come from :mod:`quadsyn.plotting`; angles are drawn in
degrees, every axis names its unit, legends sit below the axes.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .. import plotting as style

W = 5.8      # figure width [in]: two figures side by side on the page

ERRORS = (("e_x", "x error"), ("e_y", "y error"), ("e_z", "z error"), ("e_psi", "yaw error"))



def _stacked(fig, axs, title: str):
    """Finish a column of time panels: the title on top, time below, the legend outside."""
    axs[0].set_title(title)
    axs[-1].set_xlabel("t [s]")
    style.legend_outside(fig, axs)
    return fig

def paths(traces: dict):
    """The path in the x-y and x-z planes with the reference."""
    fig, axs = plt.subplots(1, 2, figsize=(W, 3.4), layout="constrained")
    first = next(iter(traces.values()))
    for ax, (i, j) in zip(axs, (("x", "y"), ("x", "z"))):
        ax.plot(first[f"{i}_ref"], first[f"{j}_ref"], color="k", lw=1.0, ls=(0, (4, 2)),
                label="reference")
        for name, df in traces.items():
            ax.plot(df[i], df[j], lw=1.2, label=name, **style.line(name))
            ax.plot(df[i].iloc[:1], df[j].iloc[:1], "o", ms=4, color=style.colour(name))
        ax.set_xlabel(style.label(i))
        ax.set_ylabel(style.label(j))
        ax.set_title(f"path, {i}–{j} plane")
        clamped = style.clamp_noise(ax, "m", "x") | style.clamp_noise(ax, "m", "y")
        if not clamped:                    # equal scales, unless one axis is only noise
            ax.set_aspect("equal", adjustable="datalim")
    style.legend_outside(fig, axs)
    return fig


def _shade_windows(ax, windows: dict | None) -> None:
    """Grey: the transient part of each reference segment; dotted: a set-point change."""
    for k, seg in enumerate((windows or {}).get("segments", [])):
        ax.axvspan(seg["t_start"], seg["steady_from_s"], color="0.92", zorder=0,
                   label="_transient" if k else "transient window")
        if k:
            ax.axvline(seg["t_start"], color="0.4", ls=":", lw=0.9)


def tracking_errors(traces: dict, metrics: dict):
    """Reference minus actual per axis over time (x, y, z in m; yaw in deg), steady windows
    white and transient windows grey."""
    fig, axs = plt.subplots(4, 1, figsize=(W, 6.4), sharex=True, layout="constrained")
    windows = next(iter(metrics.values())).get("windows")
    for ax, (col, what) in zip(axs, ERRORS):
        _shade_windows(ax, windows)
        for name, df in traces.items():
            ax.plot(df["t"], style.display(col, df[col]), lw=1.0, label=name, **style.line(name))
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(style.label(col, what))
        style.clamp_noise(ax, style.unit(col))
    return _stacked(fig, axs, "tracking error (reference − actual); grey: transient window")


def _bound_lines(ax, name: str, values, scale, shared: bool) -> None:
    for v in values:
        if v is not None and np.isfinite(v):
            kw = {"color": "k"} if shared else {"color": style.colour(name)}
            ax.axhline(float(scale(v)), lw=0.9, ls=(0, (6, 3)), alpha=0.8, **kw,
                       label="input bound" if shared else f"bound ({name})")


def _bounds_of(constraints: dict, names: list, attr: str, i: int):
    vals = {}
    for c in names:
        b = getattr(constraints.get(c), attr, None) if constraints.get(c) else None
        if b is not None and np.ndim(b) == 1 and i < len(b):
            vals[c] = float(b[i])
    return vals


def _draw_bounds(ax, constraints, names, i, scale) -> None:
    for attr in ("u_min", "u_max"):
        vals = _bounds_of(constraints, names, attr, i)
        if not vals:
            continue
        if len(set(vals.values())) == 1:
            _bound_lines(ax, "", [next(iter(vals.values()))], scale, True)
        else:
            for c, v in vals.items():
                _bound_lines(ax, c, [v], scale, False)


def inputs(traces: dict, inputs_of: list, constraints: dict):
    """The commands sent (held between control instants) with each controller's input bounds."""
    n = len(inputs_of)
    fig, axs = plt.subplots(n, 1, figsize=(W, 1.35 * n + 1.0), sharex=True,
                            layout="constrained")
    axs = np.atleast_1d(axs)
    names = list(traces)
    for i, (ax, col) in enumerate(zip(axs, inputs_of)):
        for name, df in traces.items():
            if col in df:
                ax.plot(df["t"], style.display(col, df[col]), lw=1.0, label=name,
                        drawstyle="steps-post", **style.line(name))
        _draw_bounds(ax, constraints, names, i, lambda v, c=col: style.display(c, v))
        ax.set_ylabel(style.label(col))
        style.clamp_noise(ax, style.unit(col))
    return _stacked(fig, axs, "commands sent, with the stated input bounds (dashed)")


def control_samples(df, period: float | None):
    """Times and commands at the control instants k * period (the trace holds each command)."""
    t = df["t"].to_numpy()
    if not period:
        return t, None
    ct = np.arange(0.0, t[-1] + 1e-9, period)
    return ct, np.minimum(np.searchsorted(t, ct - 1e-9), len(t) - 1)


def input_rates(traces: dict, inputs_of: list, constraints: dict, metrics: dict):
    """Change of each command per control step of the controllers that state rate limits, with
    the limits; None when no controller of the scenario states one."""
    limited = [c for c in traces if constraints.get(c) is not None
               and getattr(constraints[c], "du_max", None) is not None]
    if not limited:
        return None
    n = len(inputs_of)
    fig, axs = plt.subplots(n, 1, figsize=(W, 1.35 * n + 1.0), sharex=True,
                            layout="constrained")
    axs = np.atleast_1d(axs)
    for name, df in traces.items():
        if name not in limited:
            continue
        period = (metrics[name].get("control_period_s") or {}).get("actual")
        ct, idx = control_samples(df, period)
        if idx is None:
            continue
        for ax, col in zip(axs, inputs_of):
            if col in df:
                u = style.display(col, df[col].to_numpy()[idx])
                ax.plot(ct[1:], np.diff(u), lw=0.9, label=name, drawstyle="steps-post",
                        **style.line(name))
    for i, (ax, col) in enumerate(zip(axs, inputs_of)):
        vals = {c: float(constraints[c].du_max[i]) for c in limited
                if i < len(constraints[c].du_max)}
        for c, v in vals.items():
            for s in (-v, v):
                ax.axhline(float(style.display(col, s)), color=style.colour(c), lw=0.9,
                           ls=(0, (6, 3)), label=f"rate limit ({c})")
        u = style.unit(col)
        ax.set_ylabel(f"Δ{col} [{u}]" if u else f"Δ{col}")
        style.clamp_noise(ax, u)
    return _stacked(fig, axs, "change of the command per control step, with the rate limits")


def bounded_states(traces: dict, constraints: dict):
    """States that a controller bounds (e.g. roll and pitch of the motor level), with the
    bounds, or None when no controller bounds a state of the trace."""
    cols = []
    for c, df in traces.items():
        for s in getattr(constraints.get(c), "state_bounds", {}) or {}:
            if s in df and s not in cols:
                cols.append(s)
    if not cols:
        return None
    fig, axs = plt.subplots(len(cols), 1, figsize=(W, 1.5 * len(cols) + 1.0), sharex=True,
                            layout="constrained")
    axs = np.atleast_1d(axs)
    for ax, col in zip(axs, cols):
        for name, df in traces.items():
            if col in df:
                ax.plot(df["t"], style.display(col, df[col]), lw=1.0, label=name,
                        **style.line(name))
        seen = set()
        for c in traces:
            b = (getattr(constraints.get(c), "state_bounds", {}) or {}).get(col)
            if b is not None and tuple(b) not in seen:
                seen.add(tuple(b))
                for v in b:
                    ax.axhline(float(style.display(col, v)), color="k", lw=0.9,
                               ls=(0, (6, 3)), label="state bound")
        ax.set_ylabel(style.label(col))
        style.clamp_noise(ax, style.unit(col))
    return _stacked(fig, axs, "states the controllers bound, with their bounds")


def solve_time_cdf(metrics: dict):
    """Empirical distribution of the controller step time, with each control period marked
    (a step that takes longer than the period would miss its deadline on a flight computer)."""
    fig, ax = plt.subplots(figsize=(W, 3.4), layout="constrained")
    periods = {}
    for name, m in metrics.items():
        q = (m.get("step_time_ms") or {}).get("quantiles")
        if not q:
            continue
        levels = np.linspace(0.0, 1.0, len(q))
        ax.plot(np.maximum(q, 1e-4), levels, lw=1.4, label=name, drawstyle="steps-post",
                **style.line(name))
        p = (m.get("control_period_s") or {}).get("actual")
        if p:
            periods.setdefault(round(p * 1e3, 6), []).append(name)
    for k, (p, who) in enumerate(periods.items()):
        ax.axvline(p, color="k", lw=1.2, ls=style.VARIANT_STYLES[k % len(style.VARIANT_STYLES)],
                   label=f"control period {p:.4g} ms ({', '.join(who)})")
    ax.set_xscale("log")
    ax.set_xlabel("controller step time [ms] (wall clock)")
    ax.set_ylabel("fraction of steps ≤")
    ax.set_ylim(0, 1.02)
    ax.set_title("step time distribution against the control period")
    style.legend_outside(fig, ax, ncol=3 if len(metrics) > 2 else None)
    return fig
