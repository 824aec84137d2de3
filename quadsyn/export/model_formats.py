"""``quadsyn export MODEL.yaml --format python-control|matlab|json --out DIR``: an identified
velocity model as a file python-control or MATLAB loads directly.

What is written is the model linearized about hover (:func:`quadsyn.models.equations.
hover_linearization`: state (eta, mu), input mu_ref, output the state), which for eq. 20 is
the four decoupled axes e^{-tau_i s} / (m_i s + c_i) integrated into eta by J(psi0); the per-input
delays beside it (MATLAB ``'InputDelay'``; python-control has no delay element: the delays are
given, and a Padé form is built on request), and the coupling terms of M(omega), C(omega) by
axis, which are nonlinear (each carries omega) and so not part of A, B:

- ``python-control``: ``quadsyn_model.py``, a module needing only numpy and control:
  ``m = runpy.run_path("quadsyn_model.py")``; ``m["sys"]`` (StateSpace), ``m["axes"]``
  (TransferFunction per axis), ``m["pade_delayed"](order)``;
- ``matlab``: ``quadsyn_model.m``, a script building ``sys = ss(...)`` with ``'InputDelay'``
  and the per-axis ``tf`` objects, ``G = append(...)``;
- ``json``: ``quadsyn_model.json``, the matrices, names, delays, transfer functions and coupling
  (``control.ss(d["A"], d["B"], d["C"], d["D"])``).
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

from .. import __version__
from ..artifacts import artifact_path, check_output, read_yaml, sha256, staged_dir
from ..errors import ModelError, RecipeError
from ..models.equations import axis_transfer_functions, coupling_terms, hover_linearization
from ..models.model_file import read_model_file
from ..models.velocity import AXES, PARAM_NAMES, VelocityModel

FORMATS = {"python-control": "quadsyn_model.py", "matlab": "quadsyn_model.m",
           "json": "quadsyn_model.json"}
EXPORT_FORMAT = 1          # of the files written here (the JSON carries it)


def is_model_doc(doc) -> bool:
    """Whether a YAML mapping read from a file is a model file (``kind: velocity``, params)
    rather than a controller artifact (``type``, ``level``)."""
    return isinstance(doc, dict) and doc.get("kind") == "velocity" and "params" in doc \
        and "type" not in doc


def looks_like_model(path: Path) -> bool:
    """Whether ``path`` holds a model file; False for anything unreadable (the controller
    export then says what is wrong with it).

    Parameters
    ----------
    path : Path
        The file ``quadsyn export`` was given.
    """
    try:
        return Path(path).is_file() and is_model_doc(read_yaml(path, error=ModelError))
    except (OSError, ModelError, RecipeError):
        return False


def _wrapped(text: str, prefix: str) -> str:
    return textwrap.fill(text, 92, initial_indent=prefix, subsequent_indent=prefix)


def _py_matrix(rows) -> str:
    return "np.array([\n" + "".join(f"    {json.dumps(r)},\n" for r in rows) + "])"


def _numbers(v) -> str:
    """``v`` (nested lists of floats) as a literal that Python and JSON read back exactly."""
    return json.dumps(v)


def model_description(path: Path, folder: Path) -> dict:
    """Everything the three writers put in their file, from the checked model file ``path``.

    Parameters
    ----------
    path : Path
        A model.yaml (read and checked as every reader does).
    folder : Path
        The folder written into (``source.path`` is relative to it).
    """
    doc = read_model_file(path)
    model = VelocityModel.from_dict(doc, str(path))
    lin = hover_linearization(model)
    return {
        "generator": "quadsyn model export", "format": EXPORT_FORMAT, "quadsyn": __version__,
        "source": {"path": artifact_path(path, folder), "sha256": sha256(path)},
        "model": {"kind": "velocity", "structure": model.structure,
                  "params": {k: float(v) for k, v in zip(PARAM_NAMES, model.params)},
                  "point_of_interest": {"dx": float(model.dx), "dy": float(model.dy)},
                  **({"J2": dict(zip(AXES, map(float, model.j2)))}
                     if model.j2 is not None else {})},
        "linearization": ("about hover (mu = 0, mu_ref = 0, psi = psi0): every coupling term "
                          "of M(omega) and C(omega) carries omega and vanishes there, so A, B "
                          "are the decoupled axes integrated into eta by J(psi0); the input "
                          "delays are input_delay_s, not in A, B"),
        "operating_point": lin["operating_point"],
        "states": lin["states"], "inputs": lin["inputs"], "outputs": lin["outputs"],
        # + 0.0: no -0.0 (sin 0 in J) in the files
        "A": (lin["A"] + 0.0).tolist(), "B": (lin["B"] + 0.0).tolist(),
        "C": lin["C"].tolist(), "D": lin["D"].tolist(), "input_delay_s": lin["input_delay_s"],
        "transfer_functions": axis_transfer_functions(model),
        "coupling": coupling_terms(model),
    }


def python_control_text(d: dict) -> str:
    """The python-control module of description ``d`` (:func:`model_description`).

    Parameters
    ----------
    d : dict
        The model description.
    """
    tf_lines = "\n".join(
        f"    {axis!r}: control.tf({tf['num']!r}, {tf['den']!r}, inputs={tf['input']!r}, "
        f"outputs={tf['output']!r}, name={axis!r}),"
        for axis, tf in d["transfer_functions"].items())
    return f'''"""quadsyn velocity model for python-control (quadsyn model export, format
{d["format"]}).

Written by quadsyn {d["quadsyn"]} from {d["source"]["path"]}
(sha256 {d["source"]["sha256"]}).
The velocity-input model M(omega) mu_dot + C(omega) mu = mu_ref(t - tau), eta_dot = J(psi) mu
(Drones 2023, eq. 20) linearized
{_wrapped(d["linearization"], "")}.

    import runpy
    m = runpy.run_path("quadsyn_model.py")
    sys = m["sys"]                      # control.StateSpace, inputs mu_ref, outputs (eta, mu)
    m["axes"]["u_l"]                    # mu_i / mu_ref_i without its delay, per axis
    m["pade_delayed"](5)                # sys with a Pade approximation of each input delay

python-control has no pure delay: INPUT_DELAY_S gives them (a response to an input is the
undelayed one shifted by its delay), pade_delayed approximates them. COUPLING lists the
nonlinear terms of M(omega), C(omega) that the linearization leaves out.
"""

import control
import numpy as np

STATES = {d["states"]!r}
INPUTS = {d["inputs"]!r}
OUTPUTS = {d["outputs"]!r}
A = {_py_matrix(d["A"])}
B = {_py_matrix(d["B"])}
C = {_py_matrix(d["C"])}
D = {_py_matrix(d["D"])}
INPUT_DELAY_S = dict(zip(INPUTS, {_numbers(d["input_delay_s"])}))
PARAMS = {_numbers(d["model"]["params"])}
POINT_OF_INTEREST = {_numbers(d["model"]["point_of_interest"])}
TRANSFER_FUNCTIONS = {_numbers(d["transfer_functions"])}
COUPLING = {_numbers(d["coupling"])}
SOURCE = {_numbers(d["source"])}

sys = control.ss(A, B, C, D, states=STATES, inputs=INPUTS, outputs=OUTPUTS,
                 name="quadsyn_velocity_hover")
axes = {{
{tf_lines}
}}


def pade_delayed(order=5):
    """sys with each input delayed by its Pade approximation of ``order``."""
    blocks = [control.ss(control.tf(*control.pade(INPUT_DELAY_S[u], order)))
              for u in INPUTS]
    delays = control.append(*blocks)
    delayed = control.series(delays, sys)
    return control.ss(delayed.A, delayed.B, delayed.C, delayed.D, inputs=INPUTS,
                      outputs=OUTPUTS, name="quadsyn_velocity_hover_pade")
'''


def _m_matrix(rows) -> str:
    return "[" + ";\n     ".join(" ".join(repr(float(v)) for v in row) for row in rows) + "]"


def _m_cell(names) -> str:
    return "{" + ", ".join(f"'{n}'" for n in names) + "}"


def matlab_text(d: dict) -> str:
    """The MATLAB script of description ``d`` (:func:`model_description`).

    Parameters
    ----------
    d : dict
        The model description.
    """
    delays = " ".join(repr(v) for v in d["input_delay_s"])
    tfs, names = [], []
    for axis, tf in d["transfer_functions"].items():
        num = " ".join(repr(v) for v in tf["num"])
        den = " ".join(repr(v) for v in tf["den"])
        tfs.append(f"G_{axis} = tf([{num}], [{den}], 'InputDelay', {tf['delay_s']!r}, "
                   f"'InputName', '{tf['input']}', 'OutputName', '{axis}');")
        names.append(f"G_{axis}")
    coupling = "\n".join(
        f"%   {c['matrix']}({c['row']}, {c['column']}) += {c['coefficient']!r} * omega^"
        f"{c['omega_power']}   ({c['param']} * {c['offset']})" for c in d["coupling"])
    return f"""% quadsyn velocity model for MATLAB (quadsyn model export, format {d["format"]}).
% Written by quadsyn {d["quadsyn"]} from {d["source"]["path"]}
% (sha256 {d["source"]["sha256"]}).
% M(omega) mu_dot + C(omega) mu = mu_ref(t - tau), eta_dot = J(psi) mu (Drones 2023, eq. 20),
% linearized
{_wrapped(d["linearization"], "% ")}.
% Run it (run('quadsyn_model.m')) to get sys (ss with InputDelay), G_<axis> (tf per axis,
% mu_i / mu_ref_i with its delay) and G = append(G_u_l, G_u_m, G_u_n, G_omega).
% Coupling terms of M(omega), C(omega) left out by the linearization (nonlinear in omega):
{coupling}
A = {_m_matrix(d["A"])};
B = {_m_matrix(d["B"])};
C = {_m_matrix(d["C"])};
D = {_m_matrix(d["D"])};
sys = ss(A, B, C, D, 'StateName', {_m_cell(d["states"])}, ...
         'InputName', {_m_cell(d["inputs"])}, ...
         'OutputName', {_m_cell(d["outputs"])}, ...
         'InputDelay', [{delays}]');
{chr(10).join(tfs)}
G = append({", ".join(names)});
"""


def export_model(path: Path, fmt: str, out: Path) -> Path:
    """Write the model file ``path`` in format ``fmt`` into the folder ``out`` (one quadsyn
    owns); return the file written.

    Parameters
    ----------
    path : Path
        A model.yaml (identify's, or any model file quadsyn reads).
    fmt : str
        One of :data:`FORMATS`.
    out : Path
        The folder to write (created; replaced only when quadsyn wrote it).
    """
    path, out = Path(path), Path(out)
    if fmt not in FORMATS:
        raise RecipeError(f"--format should be one of {', '.join(FORMATS)} but is {fmt!r}")
    target = check_output(out)                          # refused before any work
    if not path.is_file():
        raise ModelError(f"{path}: " + ("is not a regular file (expected a model.yaml)"
                                        if path.exists() else "no such model file"))
    doc = read_yaml(path, error=ModelError)
    if not is_model_doc(doc):
        what = f"a controller (type {doc.get('type')!r})" if "type" in doc else "not a model file"
        raise ModelError(f"{path}: is {what}; --format writes a model.yaml (kind: velocity) for "
                         "python-control or MATLAB, a controller is exported as C without "
                         "--format")
    d = model_description(path, target)
    text = {"python-control": python_control_text, "matlab": matlab_text,
            "json": lambda d: json.dumps(d, indent=1) + "\n"}[fmt](d)
    with staged_dir(target) as tmp:
        (tmp / FORMATS[fmt]).write_text(text)
    return target / FORMATS[fmt]
