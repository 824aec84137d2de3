"""Eq. 20 written out for other tools: the ``equations`` block of ``model.yaml`` and the model
linearized about hover.

The velocity model is M(omega) mu_dot + C(omega) mu = mu_ref(t - tau) with mu = (u_l, u_m, u_n,
omega) (:mod:`quadsyn.models.velocity`). Its structure, by axis:

- the diagonal: axis i is the first-order lag m_i mu_i' + c_i mu_i = mu_ref_i(t - tau_i), i.e.
  the transfer function mu_i(s) / mu_ref_i(s) = e^{-tau_i s} / (m_i s + c_i), with (m_i, c_i) =
  (p1, p9), (p3, p11), (p5, p13), (p8, p18) for u_l, u_m, u_n, omega; a ``second_order`` model
  adds J2_i s^2 to the denominator;
- the coupling (:data:`COUPLING`): every other term of M and C, each a parameter times a
  point-of-interest offset times omega or omega^2. All vanish at omega = 0, and with the offsets
  at zero (the M100's identified models) the model is the four axes alone.

So the model linearized about hover (mu = 0, mu_ref = 0, any constant heading psi0) is exactly the
four axes with the kinematics eta_dot = J(psi0) mu: :func:`hover_linearization`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from .velocity import (
    AXES,
    DIAGONAL_PAIRS,
    INPUT_NAMES,
    SECOND_ORDER_STATES,
    STATE_NAMES,
    VelocityModel,
    damping_matrix,
    inertia_matrix,
    jacobian,
    param_index,
)

# every term of M and C but their constant diagonal, as inertia_matrix / damping_matrix build
# them: (matrix, row, column, parameter, offset factor, power of omega); the cell's value is
# parameter * offset factor * omega^power (the tests rebuild both matrices from this table)
COUPLING = (
    ("M", "u_l", "omega", "p2", "dx", 1),
    ("M", "u_m", "omega", "p4", "dy", 1),
    ("M", "omega", "u_l", "p6", "dx", 1),
    ("M", "omega", "u_m", "p7", "dy", 1),
    ("C", "u_l", "omega", "p10", "dx", 1),
    ("C", "u_m", "omega", "p12", "dy", 1),
    ("C", "omega", "u_l", "p14", "dy", 2),
    ("C", "omega", "u_m", "p15", "dx", 2),
    ("C", "omega", "omega", "p16", "dx^2", 2),
    ("C", "omega", "omega", "p17", "dy^2", 2),
)
FORM = "M(omega) mu_dot + C(omega) mu = mu_ref(t - tau);  eta_dot = J(psi) mu"
FORM_SECOND_ORDER = ("J2 mu_ddot + M(omega) mu_dot + C(omega) mu = mu_ref(t - tau);  "
                     "eta_dot = J(psi) mu")
# prose of the block: written for the reader, not compared on read (its wording may change)
PROSE = ("form", "transfer_function", "coupling_note", "kinematics")
KINEMATICS = ("J(psi) = [[cos psi, -sin psi, 0, -(dx sin psi + dy cos psi)], "
              "[sin psi, cos psi, 0, dx cos psi - dy sin psi], [0, 0, 1, 0], [0, 0, 0, 1]]")


def _offset(model: VelocityModel, factor: str) -> float:
    return {"dx": model.dx, "dy": model.dy, "dx^2": model.dx ** 2,
            "dy^2": model.dy ** 2}[factor]


def axis_transfer_functions(model: VelocityModel) -> dict:
    """Per axis the transfer function mu_i(s) / mu_ref_i(s) of the diagonal of eq. 20.

    Parameters
    ----------
    model : VelocityModel
        The model (any structure).

    Returns
    -------
    dict
        Axis name -> ``{input, output, num, den, delay_s}``: ``num`` and ``den`` are
        polynomial coefficients in s, highest power first (den = [m, c], or [J2, m, c] for a
        second_order model), and the input is delayed by ``delay_s``.
    """
    out = {}
    for i, (axis, (m, c)) in enumerate(zip(AXES, DIAGONAL_PAIRS)):
        den = [float(model.params[param_index(m)]), float(model.params[param_index(c)])]
        if model.j2 is not None:
            den = [float(model.j2[i])] + den
        out[axis] = {"input": INPUT_NAMES[i], "output": axis, "num": [1.0], "den": den,
                     "delay_s": float(model.delay_s[i])}
    return out


def coupling_terms(model: VelocityModel) -> list[dict]:
    """The coupling terms of eq. 20 (:data:`COUPLING`) with their coefficients.

    Parameters
    ----------
    model : VelocityModel
        The model.

    Returns
    -------
    list of dict
        One per term: ``matrix`` (M or C), ``row`` and ``column`` (axis names), ``param``,
        ``offset`` (dx, dy, dx^2 or dy^2), ``omega_power`` and ``coefficient`` = param *
        offset: the term adds coefficient * omega^omega_power to that cell.
    """
    return [{"matrix": mat, "row": row, "column": col, "param": p, "offset": off,
             "omega_power": k,
             "coefficient": float(model.params[param_index(p)] * _offset(model, off))}
            for mat, row, col, p, off, k in COUPLING]


def equations_block(model: VelocityModel) -> dict:
    """The ``equations`` block identify writes into ``model.yaml``: the equation, per axis its
    parameters and transfer function with its delay, and the coupling terms by axis.

    Parameters
    ----------
    model : VelocityModel
        The model the block describes (it is derived from its params, delays, offsets, J2).
    """
    tfs = axis_transfer_functions(model)
    axes = {}
    for axis, (m, c) in zip(AXES, DIAGONAL_PAIRS):
        params = {"M": m, "C": c, **({"J2": f"J2.{axis}"} if model.j2 is not None else {})}
        tf = tfs[axis]
        axes[axis] = {"input": tf["input"], "params": params,
                      "transfer_function": {"num": tf["num"], "den": tf["den"],
                                            "delay_s": tf["delay_s"]}}
    return {"form": FORM if model.j2 is None else FORM_SECOND_ORDER,
            "transfer_function": "mu_i(s) / mu_ref_i(s) = e^{-delay_s s} num(s) / den(s), "
                                 "coefficients highest power of s first",
            "state": list(AXES), "input": list(INPUT_NAMES),
            "axes": axes,
            "coupling": coupling_terms(model),
            "coupling_note": "each term adds coefficient * omega^omega_power to M[row, column] "
                             "or C[row, column]; all vanish at omega = 0 (hover)",
            "kinematics": KINEMATICS,
            "point_of_interest": {"dx": float(model.dx), "dy": float(model.dy)}}


def check_equations(block, model: VelocityModel, where: str) -> None:
    """Refuse an ``equations`` block that is not the one ``model`` gives (a file whose two
    descriptions of the model disagree would be read one way by quadsyn and another by a tool
    reading the block), naming the first key that differs.

    Parameters
    ----------
    block : object
        The ``equations`` value read from the file.
    model : VelocityModel
        The model built from the same file's params, delay_s, point_of_interest and J2.
    where : str
        The file (named in the message).
    """
    want = {k: v for k, v in equations_block(model).items() if k not in PROSE}
    if isinstance(block, dict):
        block = {k: v for k, v in block.items() if k not in PROSE}

    def walk(got, exp, key):
        if isinstance(exp, dict):
            if not isinstance(got, dict):
                return key, got, exp
            for k in sorted(set(got) | set(exp), key=lambda k: (k not in exp, str(k))):
                if k not in exp or k not in got:
                    return f"{key}.{k}", got.get(k, "(missing)"), exp.get(k, "(no such key)")
                bad = walk(got[k], exp[k], f"{key}.{k}")
                if bad:
                    return bad
            return None
        if isinstance(exp, list):
            if not isinstance(got, list) or len(got) != len(exp):
                return key, got, exp
            for i, (g, e) in enumerate(zip(got, exp)):
                bad = walk(g, e, f"{key}[{i}]")
                if bad:
                    return bad
            return None
        if isinstance(exp, float):
            ok = (isinstance(got, (int, float)) and not isinstance(got, bool)
                  and abs(float(got) - exp) <= 1e-12 * max(1.0, abs(exp)))
            return None if ok else (key, got, exp)
        return None if got == exp else (key, got, exp)

    bad = walk(block, want, "equations")
    if bad:
        key, got, exp = bad
        from ..checks import short
        raise ModelError(f"{where}: {key} is {short(got)} but params, delay_s and "
                         f"point_of_interest give {short(exp)}; the block is written from them "
                         "by identify: remove it (quadsyn reads params) or identify again")


def hover_linearization(model: VelocityModel, psi0: float = 0.0) -> dict:
    """The model linearized about hover: x_dot = A x + B u, y = C x + D u, x and u as
    :meth:`VelocityModel.f` has them (eta, mu [, mu_dot]) and mu_ref, y = x.

    At mu = 0 every coupling term of M(omega) and C(omega) vanishes and so does every
    derivative of them times mu or of M^-1 times (mu_ref - C mu), so A and B hold M(0), C(0) (their
    diagonals) and J(psi0): the four axes of :func:`axis_transfer_functions` integrated into
    eta. The input delays are not in A, B (``input_delay_s``).

    Parameters
    ----------
    model : VelocityModel
        The model.
    psi0 : float
        The heading of the operating point [rad].

    Returns
    -------
    dict
        ``A``, ``B``, ``C``, ``D`` (ndarrays), ``states``, ``inputs``, ``outputs`` (names),
        ``input_delay_s`` (per input) and ``operating_point``.
    """
    M0, C0 = inertia_matrix(model.params, 0.0, model.dx, model.dy), \
        damping_matrix(model.params, 0.0, model.dx, model.dy)
    J = jacobian(psi0, model.dx, model.dy)
    Z, I = np.zeros((4, 4)), np.eye(4)
    if model.j2 is None:
        Minv = np.linalg.inv(M0)
        A = np.block([[Z, J], [Z, -Minv @ C0]])
        B = np.vstack([Z, Minv])
        states = STATE_NAMES
    else:
        J2inv = np.diag(1.0 / model.j2)
        A = np.block([[Z, J, Z], [Z, Z, I], [Z, -J2inv @ C0, -J2inv @ M0]])
        B = np.vstack([Z, Z, J2inv])
        states = STATE_NAMES + SECOND_ORDER_STATES
    n = A.shape[0]
    return {"A": A, "B": B, "C": np.eye(n), "D": np.zeros((n, 4)), "states": list(states),
            "inputs": list(INPUT_NAMES), "outputs": list(states),
            "input_delay_s": [float(d) for d in model.delay_s],
            "operating_point": {"psi": float(psi0), "eta": [0.0, 0.0, 0.0, float(psi0)],
                                "mu": [0.0] * 4, "mu_ref": [0.0] * 4}}
