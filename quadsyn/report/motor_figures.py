"""Report figures of the motor level: terminal-set projections and traces with their bounds."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..sets.polytope import Polytope  # noqa: E402

# (subsystem, pair of its state indices) shown for each terminal set
PROJECTIONS = (("x", (1, 2)), ("x", (2, 3)), ("y", (1, 2)), ("y", (2, 3)), ("z", (0, 1)),
               ("yaw", (0, 1)))


def terminal_set_figure(art: dict):
    """Projections of each subsystem's terminal set (and of its state constraints)."""
    fig, axes = plt.subplots(2, 3, figsize=(12, 7))
    for ax, (s, dims) in zip(axes.ravel(), PROJECTIONS):
        sub = art["subsystems"][s]
        ts = sub["terminal_set"]
        P = Polytope(np.asarray(ts["A"], float), np.asarray(ts["b"], float))
        poly = P.projection(dims)
        if poly.shape[0] >= 3:
            closed = np.vstack([poly, poly[:1]])
            ax.fill(closed[:, 0], closed[:, 1], alpha=0.3, color="tab:blue")
            ax.plot(closed[:, 0], closed[:, 1], color="tab:blue", lw=1)
        names = sub["states"]
        if s in ("x", "y") and 1 in dims:                       # the angle bound
            lim = np.deg2rad(art["angle_limit_deg"] - art.get("angle_tightening_deg", 0.0))
            axis = ax.axvline if dims[0] == 1 else ax.axhline
            for v in (-lim, lim):
                axis(v, color="k", ls="--", lw=0.8)
        ax.set_xlabel(names[dims[0]])
        ax.set_ylabel(names[dims[1]])
        ax.set_title(f"{s}: {ts['n_rows']} rows, {ts['vertex_count']} vertices, "
                     f"{ts['iterations']} it.", fontsize=9)
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{art['name']}: maximal invariant terminal sets (projections)")
    fig.tight_layout()
    return fig


def trace_figure(scenario: str, controller: str, df, art: dict | None):
    """Pose and reference, roll/pitch with their bound, motor inputs with their limits."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    t = df["t"].to_numpy()
    ax = axes[0]
    for a, c in zip(("x", "y", "z"), ("tab:blue", "tab:orange", "tab:green")):
        if a in df:
            ax.plot(t, df[a], color=c, label=a)
        if f"{a}_ref" in df:
            ax.plot(t, df[f"{a}_ref"], color=c, ls="--", lw=0.8)
    if "gamma" in df:
        ax.plot(t, df["gamma"], color="tab:red", label="yaw [rad]")
    if "psi_ref" in df:
        ax.plot(t, df["psi_ref"], color="tab:red", ls="--", lw=0.8)
    ax.set_ylabel("position [m] / yaw [rad]")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1]
    for a in ("alpha", "beta"):
        if a in df:
            ax.plot(t, np.rad2deg(df[a]), label=a)
    if art is not None and art.get("type") in ("linear_mpc", "offset_free_mpc"):
        for v in (-art["angle_limit_deg"], art["angle_limit_deg"]):
            ax.axhline(v, color="k", ls="--", lw=0.8)
    ax.set_ylabel("roll, pitch [deg]")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[2]
    for u in ("u1", "u2", "u3", "u4"):
        if u in df:
            ax.plot(t, df[u], label=u, lw=1)
    if art is not None and "airframe" in art:
        for v in (art["airframe"]["u_min"], art["airframe"]["u_max"]):
            ax.axhline(v, color="k", ls="--", lw=0.8)
    ax.set_ylabel("motor input")
    ax.set_xlabel("t [s]")
    ax.legend(loc="upper right", fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{scenario} / {controller}")
    fig.tight_layout()
    return fig


def figures(artifacts: dict, traces: dict) -> list:
    """All motor-level figures: one terminal-set figure per linear controller artifact and one
    trace figure per (scenario, controller) whose controller is a motor-level artifact.

    Parameters
    ----------
    artifacts : {name: artifact dict}
    traces : {(scenario, controller): pandas.DataFrame} (SimResult.to_dataframe columns)

    Returns
    -------
    list of (title, matplotlib.figure.Figure)
    """
    out = []
    for name, art in artifacts.items():
        if art.get("level") == "motor" and "subsystems" in art:
            out.append((f"{name}: terminal sets", terminal_set_figure(art)))
    for (scenario, controller), df in traces.items():
        art = artifacts.get(controller)
        if art is not None and art.get("level") != "motor":
            continue
        if "alpha" not in df:                         # not a rigid-body trace
            continue
        out.append((f"{scenario} / {controller}", trace_figure(scenario, controller, df, art)))
    return out
