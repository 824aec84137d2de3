"""One look for every report figure: colour per controller, line style per variant, units, the
figure style and the embedding of a figure in a page.

The figure modules of the report and of the controller families draw with these helpers; this
module imports nothing of quadsyn, so a controller family's figures beside it need no report/.

A controller named ``base-variant`` (``kin-nodelay``, ``nmpc-abs``, ``ofmpc-kf``) is drawn in the
colour of ``base`` with the variant's line style, so a variant sits beside its base in every
figure. :func:`use` fixes the colours for one report from all its controller names (in the
order given); the family figure modules call :func:`line` too, so a controller has one colour
across the page.

Units: lengths in m, every angle in degrees and angular rate in deg/s on the page (the
artifacts and metrics.json stay SI, radians); :func:`display` converts a named quantity.

The look (font sizes, grid, no offset on the axes) is applied only where a report draws:
``with style():`` (or ``@style()`` on a figure function) around the figures' creation and
saving; importing this module changes no ``matplotlib.rcParams``.
"""

from __future__ import annotations

import base64
import html
import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf",
           "#e377c2", "#7f7f7f", "#bcbd22")
VARIANT_STYLES = ("--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)))
DPI = 150                      # PNG at 150 dpi, shown at about 1x of a 1150 px page: sharp on HiDPI
COMPACT_DPI = 90               # the identification page's and the sweep section's figures

ANGLES = {"psi", "phi", "theta", "alpha", "beta", "gamma", "yaw", "e_psi"}
RATES = {"omega", "omega_ref", "w_alpha", "w_beta", "w_gamma", "psi_rate"}
UNITS = {"x": "m", "y": "m", "z": "m", "e_x": "m", "e_y": "m", "e_z": "m", "position": "m",
         "u_l_ref": "m/s", "u_m_ref": "m/s", "u_n_ref": "m/s", "u_l": "m/s", "u_m": "m/s",
         "u_n": "m/s", "vx": "m/s", "vy": "m/s", "vz": "m/s", "T": "m/s²",
         "u1": "airframe unit", "u2": "airframe unit", "u3": "airframe unit",
         "u4": "airframe unit"}
# noise floor per unit: an axis whose data spans less is drawn over +- this, not as 1e-16 data
NOISE_FLOOR = {"m": 1e-3, "deg": 1e-2, "m/s": 1e-3, "deg/s": 1e-2, "m/s²": 1e-3}

_colours: dict[str, str] = {}
_variants: dict[str, dict[str, object]] = {}

RC = {"font.size": 10, "axes.titlesize": 10.5, "legend.fontsize": 9, "axes.labelsize": 10,
      "axes.grid": True, "grid.alpha": 0.3, "axes.formatter.useoffset": False}


def style():
    """The report's look for the figures drawn (and saved) inside: ``with style(): ...`` or
    ``@style()`` on a function; the rcParams are restored on leaving."""
    return plt.rc_context(RC)


def base_and_variant(name: str) -> tuple[str, str]:
    """``kin-nodelay`` -> (``kin``, ``nodelay``); a name without a dash is its own base."""
    base, _, variant = name.partition("-")
    return base, variant


def use(names) -> None:
    """Fix the colour of every base and the style of every variant, in the order given."""
    _colours.clear()
    _variants.clear()
    for n in names:
        _add(n)


def _add(name: str) -> None:
    base, variant = base_and_variant(name)
    if base not in _colours:
        _colours[base] = PALETTE[len(_colours) % len(PALETTE)]
    vs = _variants.setdefault(base, {"": "-"})
    if variant not in vs:
        vs[variant] = VARIANT_STYLES[(len(vs) - 1) % len(VARIANT_STYLES)]


def line(name: str) -> dict:
    """matplotlib keywords (colour, line style) of controller ``name``."""
    base, variant = base_and_variant(name)
    if base not in _colours or variant not in _variants[base]:
        _add(name)
    return {"color": _colours[base], "ls": _variants[base][variant]}


def colour(name: str) -> str:
    return line(name)["color"]


def unit(name: str) -> str:
    """Display unit of a named quantity (angles in deg, rates in deg/s)."""
    if name in ANGLES or name.endswith("_deg"):
        return "deg"
    if name in RATES:
        return "deg/s"
    return UNITS.get(name, "")


def display(name: str, values):
    """``values`` of quantity ``name`` in its display unit (radians -> degrees)."""
    v = np.asarray(values, float)
    return np.degrees(v) if name in ANGLES or name in RATES else v


def label(name: str, what: str | None = None) -> str:
    u = unit(name)
    return f"{what or name} [{u}]" if u else (what or name)


def clamp_noise(ax, unit_name: str, axis: str = "y") -> bool:
    """An axis whose data span less than the unit's noise floor shows +- the floor around the
    data instead of magnifying rounding noise (no x1e-16 axes); True when it was clamped."""
    floor = NOISE_FLOOR.get(unit_name)
    if floor is None:
        return False
    get = (lambda ln: ln.get_ydata()) if axis == "y" else (lambda ln: ln.get_xdata())
    vals = [np.asarray(get(ln), float) for ln in ax.get_lines() if len(get(ln))]
    vals = [v[np.isfinite(v)] for v in vals]
    vals = [v for v in vals if v.size]
    if not vals:
        return False
    lo, hi = min(v.min() for v in vals), max(v.max() for v in vals)
    if hi - lo >= floor:
        return False
    mid = 0.5 * (hi + lo)
    if abs(mid) < floor:
        mid = 0.0
    (ax.set_ylim if axis == "y" else ax.set_xlim)(mid - floor, mid + floor)
    return True


def legend_outside(fig, axes, ncol: int | None = None) -> None:
    """One legend for the figure, below the axes (never over the data), without duplicates."""
    handles, labels = {}, []
    for ax in np.atleast_1d(axes).ravel():
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in handles and not lab.startswith("_"):
                handles[lab] = h
                labels.append(lab)
    if handles:
        fig.legend([handles[lab] for lab in labels], labels, loc="outside lower center",
                   ncol=ncol or min(len(labels), 3), frameon=False)


def figure_html(fig, alt: str = "", fig_id: str | None = None, dpi: int = DPI,
                caption: bool = True) -> str:
    """The figure as an embedded PNG at ``dpi``, inside a ``<figure>`` with its caption (with
    ``caption=False``, the bare ``<img>``); the figure is closed."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight",
                metadata={"Software": None})           # no version string: bytes reproducible
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode()
    img = f"<img alt=\"{html.escape(alt)}\" src=\"data:image/png;base64,{data}\">"
    if not caption:
        return img
    ident = f" id='{html.escape(fig_id)}'" if fig_id else ""
    cap = f"<figcaption>{html.escape(alt)}</figcaption>" if alt else ""
    return f"<figure{ident}>{img}{cap}</figure>"
