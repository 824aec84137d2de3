"""Figures for the thrust/attitude-level NMPCs: terminal sets in the (q, v_q) planes.

:func:`figures` takes the synthesis artifacts (``terminal_region_nmpc`` artifacts give the boxes
R_delta and B, ``quasi_infinite_nmpc`` artifacts the ellipsoid Omega_alpha, drawn as its exact
projection onto each (q, v_q) plane: ``{y : y' S^{-1} y <= alpha}`` with S the 2x2 block of
``P^{-1}``) and the closed-loop traces (one DataFrame per (scenario, controller) with columns
``t, x, y, z, vx, vy, vz, T, phi, theta`` as :meth:`SimResult.to_dataframe` writes them; errors are
taken against ``x_ref, y_ref, z_ref`` when present, the reference velocity being zero for a
setpoint); colours are the report's per controller (:mod:`quadsyn.plotting`). Figures are built
with :class:`matplotlib.figure.Figure`, no pyplot state.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from .. import plotting

AXES = ("x", "y", "z")


def ellipse_projection(P, alpha: float, i: int, j: int, n: int = 200) -> np.ndarray:
    """Boundary (n, 2) of the projection of ``{x'Px <= alpha}`` onto coordinates (i, j)."""
    S = np.linalg.inv(np.asarray(P, float))[np.ix_([i, j], [i, j])]
    L = np.linalg.cholesky(S)
    th = np.linspace(0, 2 * math.pi, n)
    return math.sqrt(alpha) * (L @ np.vstack([np.cos(th), np.sin(th)])).T


def _errors(df: pd.DataFrame, q: str) -> tuple[np.ndarray, np.ndarray]:
    ref = df[f"{q}_ref"].to_numpy() if f"{q}_ref" in df else 0.0
    return df[q].to_numpy() - ref, df[f"v{q}"].to_numpy()


def _sets_on(ax, artifacts: dict, k: int) -> None:
    for name, a in artifacts.items():
        if a.get("type") == "terminal_region_nmpc":
            X, V, Xt, Vt = a["X"][k], a["V"][k], a["X_tilde"][k], a["V_tilde"][k]
            same = math.isclose(X, Xt, rel_tol=1e-6) and math.isclose(V, Vt, rel_tol=1e-6)
            if not same:                   # B drawn only where it differs from R_delta
                ax.add_patch(Rectangle((-Xt, -Vt), 2 * Xt, 2 * Vt, fill=False, ls="--",
                                       lw=1.2, color="0.45", label=f"B ({name})", zorder=3))
            ax.add_patch(Rectangle((-X, -V), 2 * X, 2 * V, fill=False, lw=2.0, color="k",
                                   label=f"R_delta = B ({name})" if same
                                   else f"R_delta ({name})", zorder=3))
        elif a.get("type") == "quasi_infinite_nmpc":
            e = ellipse_projection(a["P"], a["alpha"], k, k + 3)
            ax.plot(e[:, 0], e[:, 1], color="k", ls="-.", lw=1.6, zorder=3,
                    label=f"Omega_alpha ({name}, alpha={a['alpha']:.3g})")


def _box_extent(artifacts: dict, k: int) -> tuple[float, float]:
    xs = [a["X_tilde"][k] for a in artifacts.values() if a.get("type") == "terminal_region_nmpc"]
    vs = [a["V_tilde"][k] for a in artifacts.values() if a.get("type") == "terminal_region_nmpc"]
    return (max(xs) if xs else 0.1), (max(vs) if vs else 0.1)


def set_projections(artifacts: dict, traces: dict) -> Figure:
    """Top row: the (q, v_q) planes with every trajectory; bottom row: zoom on R_delta and B."""
    fig = Figure(figsize=(13, 8), constrained_layout=True)
    axs = fig.subplots(2, 3)
    for k, q in enumerate(AXES):
        for row in (0, 1):
            ax = axs[row, k]
            _sets_on(ax, artifacts, k)
            scens = list(dict.fromkeys(s for s, _ in traces))
            for (scen, ctrl), df in traces.items():
                e, v = _errors(df, q)
                ls = plotting.VARIANT_STYLES[scens.index(scen) % len(plotting.VARIANT_STYLES)] \
                    if scens.index(scen) else "-"
                ax.plot(e, v, lw=1.0, ls=ls, color=plotting.colour(ctrl),
                        label=f"{scen} / {ctrl}")
                ax.plot(e[:1], v[:1], "o", ms=3, color=plotting.colour(ctrl))
            ax.set_xlabel(f"{q} - {q}_ref [m]")
            ax.set_ylabel(f"v{q} [m/s]")
            ax.grid(alpha=0.3)
        xt, vt = _box_extent(artifacts, k)
        axs[1, k].set_xlim(-1.6 * xt, 1.6 * xt)
        axs[1, k].set_ylim(-1.6 * vt, 1.6 * vt)
        axs[0, k].set_title(f"axis {q}")
        axs[1, k].set_title(f"axis {q}: zoom on R_delta and B")
    fig.suptitle("terminal sets in the (q − q_ref, v_q) planes with every run "
                 "(colour: controller, line style: scenario; dot: start)")
    handles, labels = axs[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3, frameon=False)
    return fig


@plotting.style()
def figures(artifacts: dict, traces: dict) -> list[tuple[str, Figure]]:
    """``[(name, figure)]``: the terminal-set projections with every trajectory (the commands
    with their bounds are drawn per scenario by the validation report itself).

    Artifacts of other types and traces without the translational columns are skipped.
    """
    arts = {n: a for n, a in artifacts.items()
            if a.get("type") in ("terminal_region_nmpc", "quasi_infinite_nmpc")}
    cols = {"t", "x", "y", "z", "vx", "vy", "vz", "T", "phi", "theta"}
    tr = {k: df for k, df in traces.items() if cols <= set(df.columns) and k[1] in arts}
    if not arts:
        return []
    return [("terminal_sets_qv", set_projections(arts, tr))]
