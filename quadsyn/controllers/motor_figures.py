"""Report figures of the motor level: the terminal-set projections, each distinct set once.

Controllers whose terminal sets are the same (the linear MPC and its offset-free variants built
on one design) share one figure, titled with all their names. Angles are drawn in degrees (the
report's unit); the closed-loop traces with their bounds are drawn per scenario by the
validation report itself.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import plotting  # noqa: E402
from ..sets.polytope import Polytope  # noqa: E402

# (subsystem, pair of its state indices) shown for each terminal set
PROJECTIONS = (("x", (1, 2)), ("x", (2, 3)), ("y", (1, 2)), ("y", (2, 3)), ("z", (0, 1)),
               ("yaw", (0, 1)))


def terminal_set_figure(art: dict, controllers: list[str] | None = None):
    """Projections of each subsystem's terminal set (and of its angle bound), angles in deg."""
    fig, axes = plt.subplots(2, 3, figsize=(11, 6.2))
    for ax, (s, dims) in zip(axes.ravel(), PROJECTIONS):
        sub = art["subsystems"][s]
        ts = sub["terminal_set"]
        P = Polytope(np.asarray(ts["A"], float), np.asarray(ts["b"], float))
        names = sub["states"]
        scale = np.array([np.degrees(1.0) if plotting.unit(names[d]) in ("deg", "deg/s") else 1.0
                          for d in dims])
        poly = P.projection(dims) * scale
        if poly.shape[0] >= 3:
            closed = np.vstack([poly, poly[:1]])
            ax.fill(closed[:, 0], closed[:, 1], alpha=0.3, color="tab:blue")
            ax.plot(closed[:, 0], closed[:, 1], color="tab:blue", lw=1)
        if s in ("x", "y") and 1 in dims:                       # the angle bound
            lim = art["angle_limit_deg"] - art.get("angle_tightening_deg", 0.0)
            axis = ax.axvline if dims[0] == 1 else ax.axhline
            for v in (-lim, lim):
                axis(v, color="k", ls="--", lw=0.8)
        ax.set_xlabel(plotting.label(names[dims[0]]))
        ax.set_ylabel(plotting.label(names[dims[1]]))
        ax.set_title(f"{s}: {ts['n_rows']} rows, {ts['vertex_count']} vertices, "
                     f"{ts['iterations']} it.", fontsize=9)
        ax.grid(True, alpha=0.3)
    who = ", ".join(controllers or [art["name"]])
    fig.suptitle(f"{who}: maximal invariant terminal sets (projections; dashed: angle bound)")
    fig.tight_layout()
    return fig


def _set_key(art: dict) -> str:
    """What defines the figure: the terminal sets and the angle bound."""
    import json
    sets = {k: (v["terminal_set"]["A"], v["terminal_set"]["b"])
            for k, v in art["subsystems"].items()}
    return json.dumps([sets, art.get("angle_limit_deg"), art.get("angle_tightening_deg")],
                      sort_keys=True)


@plotting.style()
def figures(artifacts: dict, traces: dict) -> list:
    """One terminal-set figure per distinct set of the motor-level artifacts (controllers that
    share a set share the figure).

    Parameters
    ----------
    artifacts : {name: artifact dict}
    traces : {(scenario, controller): pandas.DataFrame} (not drawn here)

    Returns
    -------
    list of (title, matplotlib.figure.Figure)
    """
    groups: dict[str, list[str]] = {}
    for name, art in artifacts.items():
        if art.get("level") == "motor" and "subsystems" in art:
            groups.setdefault(_set_key(art), []).append(name)
    return [(f"{', '.join(names)}: terminal sets", terminal_set_figure(artifacts[names[0]],
                                                                          names))
            for names in groups.values()]
