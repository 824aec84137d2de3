"""Unit mistakes against the checks that catch them (issue 20, item 4).

    python benchmarks/unit_mistakes.py

1. The velocity scale of every real log in ../shared/data (quadsyn.logs.flightlog
   velocity_scales: the logged velocity over the derivative of the logged pose, per logged
   column, both averaged over VELOCITY_WINDOW_S), measured and nominal time: the clean values
   SCALE_OK and SCALE_REFUSE are set against. The PX4 sample log has no setpoints (quadsyn
   refuses it for that), so its scale is measured on its vehicle_local_position directly.
2. The M100 Test2 flight as logged and with each unit mistake written into a copy of the .mat
   file in a temporary folder (the variables of the M100 layout scaled: hp rows 0-2 for the
   velocities, ul_ref, um_ref, un_ref, w_ref for the commands): what quadsyn identify now says
   (warnings, or the refusal) and, for each, the model the fit gives when the checks are not
   consulted (the diagonal M and C, the static gain 1/C and the held-out fit %).
"""

import json
import tempfile
import warnings
from pathlib import Path

import numpy as np
import scipy.io as sio

from quadsyn.api import read_model
from quadsyn.errors import LogError
from quadsyn.identify.plausibility import STATIC_GAIN
from quadsyn.logs import flightlog
from quadsyn.logs.flightlog import MU, MU_WORLD, DataWarning, velocity_scales
from quadsyn.logs.readers import read_log
from quadsyn.recipe import load_recipe
from quadsyn.stages.identify import run_identify

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
M100 = DATA / "m100"
HEXA = {"dt": "dt_loop", "x": "xu", "y": "yu", "z": "zu", "psi": "psi", "u_l": "vf",
        "u_m": "vl", "u_n": "ve", "omega": "w", "u_l_ref": "vf_ref", "u_m_ref": "vl_ref",
        "u_n_ref": "ve_ref", "omega_ref": "w_ref"}
EXP1 = {"dt": "dt", "x": "h[0]", "y": "h[1]", "z": "h[2]", "psi": "h[3]", "u_l": "v[0]",
        "u_m": "v[1]", "u_n": "v[2]", "omega": "v[3]", "u_l_ref": "vref[0]",
        "u_m_ref": "vref[1]", "u_n_ref": "vref[2]", "omega_ref": "vref[3]"}
MISTAKES = [("clean", None, 1.0), ("velocities in km/h", "vel", 3.6),
            ("velocities x0.5", "vel", 0.5), ("velocities x2", "vel", 2.0),
            ("commands x10", "cmd", 10.0), ("commands x100", "cmd", 100.0)]


def clean_scales():
    cases = [(M100 / f"Test{i}.mat", None) for i in range(1, 5)]
    cases += [(M100 / "T_MinNorma_UAV_DinInv_Real_exp1.mat", EXP1),
              (DATA / "hexacopter" / "Datos_Prueba9.mat", HEXA),
              (DATA / "hexacopter" / "Datos_Prueba1.mat", HEXA)]
    print("## velocity scale of the clean logs (logged velocity / d pose / dt, per column)\n")
    print("| log | time | frame | axis 1 | axis 2 | axis 3 | yaw |")
    print("|---|---|---|---|---|---|---|")
    lo, hi, low_shape = np.inf, -np.inf, np.inf
    for path, variables in cases:
        for time in ("measured", "nominal"):
            if time == "nominal" and variables is not None:
                continue                                    # these layouts map dt only
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DataWarning)
                log = read_log(path, "mat", time=time, variables=variables)
            body = variables is not None
            vel = log.mu if body else np.column_stack([
                np.cos(log.eta[:, 3]) * log.mu[:, 0] - np.sin(log.eta[:, 3]) * log.mu[:, 1],
                np.sin(log.eta[:, 3]) * log.mu[:, 0] + np.cos(log.eta[:, 3]) * log.mu[:, 1],
                log.mu[:, 2], log.mu[:, 3]])
            width = max(flightlog.VELOCITY_WINDOW_S, 4 * float(np.median(np.diff(log.t))))
            s, _, shape = velocity_scales(log.t, log.eta, vel, body, width)
            lo, hi = min(lo, np.nanmin(s)), max(hi, np.nanmax(s))
            low_shape = min(low_shape, np.nanmin(shape))
            names = MU if body else MU_WORLD
            print(f"| {path.name} | {time} | {'body' if body else 'world'} | "
                  + " | ".join(_cell(names[j], s[j], shape[j]) for j in range(4)) + " |")
    px4 = px4_scales()
    if px4 is not None:
        s, rms, shape = px4
        print("| sample_log_small.ulg | measured | world | "
              + " | ".join(_cell(MU_WORLD[j], s[j], shape[j], rms[j]) for j in range(4)) + " |")
    print(f"\nM100 and hexacopter: scale {lo:.3f}-{hi:.3f}, shape (correlation) >= "
          f"{low_shape:.3f}; warned outside {flightlog.SCALE_OK}, refused outside "
          f"{flightlog.SCALE_REFUSE} (shape >= {flightlog.SHAPE_MIN}; below it the RMS ratio "
          "against the refusal band only)\n")


def _cell(name, scale, shape, rms=None):
    if np.isnan(shape):
        return f"{name} -"
    extra = f", RMS ratio {rms:.3f}" if rms is not None else ""
    return f"{name} {scale:.3f} (shape {shape:.2f}{extra})"


def px4_scales():
    path = DATA / "px4" / "sample_log_small.ulg"
    if not path.is_file():
        return None
    from pyulog import ULog
    lp = next(d.data for d in ULog(str(path), ["vehicle_local_position"]).data_list)
    t = np.asarray(lp["timestamp"], float) * 1e-6
    keep = np.concatenate([[True], np.diff(t) > 0])
    psi = np.pi / 2 - np.unwrap(np.asarray(lp["heading"], float)) if "heading" in lp else 0 * t
    eta = np.column_stack([lp["y"], lp["x"], -np.asarray(lp["z"], float), psi])[keep]
    rate = np.gradient(eta[:, 3], t[keep])
    vel = np.column_stack([lp["vy"], lp["vx"], -np.asarray(lp["vz"], float)])[keep]
    vel = np.column_stack([vel, rate])
    med = float(np.median(np.diff(t[keep])))
    return velocity_scales(t[keep] - t[0], eta, vel, False,
                           max(flightlog.VELOCITY_WINDOW_S, 4 * med))


def mistaken(tmp: Path, what, factor) -> Path:
    d = {k: v for k, v in sio.loadmat(M100 / "Test2.mat").items() if not k.startswith("__")}
    if what == "vel":
        d["hp"] = d["hp"].astype(float).copy()
        d["hp"][:3] *= factor
    elif what == "cmd":
        for k in ("ul_ref", "um_ref", "un_ref", "w_ref"):
            d[k] = d[k] * factor
    out = tmp / f"Test2_{what}_{factor:g}.mat"
    sio.savemat(out, d)
    return out


def identify(path, checked: bool):
    saved = (flightlog.SCALE_OK, flightlog.SCALE_REFUSE)
    if not checked:                          # the fit as it was before the checks
        flightlog.SCALE_OK = flightlog.SCALE_REFUSE = (-np.inf, np.inf)
    try:
        with tempfile.TemporaryDirectory() as tmp, \
                warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", DataWarning)
            recipe = Path(tmp) / "r.yaml"
            recipe.write_text(f"name: unit-mistake\nidentify:\n  logs: ['{path}']\n"
                              "  disturbance: none\n")
            out = run_identify(load_recipe(recipe), None, Path(tmp) / "identify")
            fit = (read_model(out / "model.yaml"),
                   json.loads((out / "metrics.json").read_text()))
        return fit, [str(w.message) for w in caught if issubclass(w.category, DataWarning)]
    except LogError as exc:
        return None, [f"refused: {exc}"]
    finally:
        flightlog.SCALE_OK, flightlog.SCALE_REFUSE = saved


def mistakes_table():
    print("## Test2 with each unit mistake (identify, held-out last 25 %)\n")
    print(f"static gain band {STATIC_GAIN}\n")
    print("| log | M (u_l, u_m, u_n, omega) | C | gain 1/C | fit % held out | quadsyn says |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, what, factor in MISTAKES:
            path = mistaken(Path(tmp), what, factor)
            fit, _ = identify(path, checked=False)
            _, said = identify(path, checked=True)
            m, c = fit[0].M_diagonal, fit[0].C_diagonal
            pct = fit[1]["validation"]["fit_percent"]
            fmt = lambda a: ", ".join(f"{x:.3g}" for x in a)  # noqa: E731
            said = [s.replace(str(path), path.name) for s in said
                    if "model identified" in s or "velocity is" in s or s.startswith("refused")]
            shown = "nothing" if not said else said[0] if len(said) == 1 else \
                f"{len(said)} warnings, the first: {said[0]}"
            print(f"| {name} | {fmt(m)} | {fmt(c)} | {fmt(1 / c)} | "
                  f"{fmt(pct[a] for a in ('u_l', 'u_m', 'u_n', 'omega'))} | {shown} |")


def one_axis_table():
    """x2 and x0.5 on one velocity axis at a time of every M100 test flight: what the log
    reader says (the per-axis band, or the spread against the other axes: AXIS_SPREAD)."""
    print("\n## one velocity axis scaled alone (M100 Test1-4, measured time)\n")
    print("| log | axis | factor | said |")
    print("|---|---|---|---|")
    caught = total = 0
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(1, 5):
            for axis in range(3):
                for factor in (2.0, 0.5):
                    d = {k: v for k, v in sio.loadmat(M100 / f"Test{i}.mat").items()
                         if not k.startswith("__")}
                    d["hp"] = d["hp"].astype(float)
                    d["hp"][axis] *= factor
                    path = Path(tmp) / "x.mat"
                    sio.savemat(path, d)
                    with warnings.catch_warnings(record=True) as w:
                        warnings.simplefilter("always", DataWarning)
                        try:
                            read_log(path, "mat")
                            said = [str(x.message).split(": ", 1)[1] for x in w
                                    if issubclass(x.category, DataWarning)
                                    and "velocit" in str(x.message)]
                            said = "warned: " + said[0][:70] if said else "nothing"
                        except LogError as exc:
                            said = "refused: " + str(exc).split(": ", 1)[1][:70]
                    total += 1
                    caught += said != "nothing"
                    print(f"| Test{i} | {MU_WORLD[axis]} | x{factor:g} | {said} |")
    print(f"\n{caught} of {total} single-axis mistakes warned or refused "
          f"(AXIS_SPREAD = {flightlog.AXIS_SPREAD})")


if __name__ == "__main__":
    clean_scales()
    one_axis_table()
    mistakes_table()
