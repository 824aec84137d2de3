"""C export of the baseline laws (``kinematic``, ``dynamic_compensation``, ``flown_law``).

The step is the controller's own CasADi step function (:func:`quadsyn.controllers.step_functions
.build_baseline_step`: the state predicted over each axis' delay from the commands in flight,
then eq. 25 or eq. 29-30 per axis), generated as C; a hand-written wrapper keeps the history of
the commands sent, exactly as the Python controller does. The law's options (``damping``,
``law_model``) are constants of the generated function; with ``command_derivative:
backward_difference`` the wrapper's state also keeps the previous mu_c and whether a step has
run since init (the derivative is 0 at the first step), as the Python controller does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import RecipeError
from .c_files import c_prefix, generate, harness, makefile, work_decl

KINEMATIC = ("the kinematic law, eq. 25: mu_ref = J^-1(psi) [eta_d_dot + "
             "K2 tanh(K2^-1 K1 eta_tilde)]")


def _law(ctrl) -> str:
    """The law the step computes, in words, with its options."""
    if not hasattr(ctrl, "K3"):
        return KINEMATIC
    damped = "mu_c" if ctrl.damping == "commanded" else "mu"
    text = (f"the dynamic compensation, eq. 29-30: mu_ref = M sigma + C {damped}, "
            "sigma = mu_c_dot + K4 tanh(K4^-1 K3 (mu_c - mu))")
    text += (",\n *   mu_c_dot = (mu_c_k - mu_c_k-1) / PERIOD_S (0 at the first step after init)"
             if ctrl.command_derivative == "backward_difference" else
             ",\n *   mu_c_dot the exact rate of eq. 25 (chain rule)")
    if ctrl.law_model is not None:
        M, C = (", ".join(f"{v:.6g}" for v in a) for a in ctrl.law_model)
        text += f",\n *   the law's own diagonal model M = [{M}], C = [{C}]"
    return text


def _backward(ctrl) -> bool:
    return getattr(ctrl, "command_derivative", "exact") == "backward_difference"


def _header(p: str, art: dict, ctrl, rows: int) -> str:
    P = p.upper()
    tau = ", ".join(f"{v:.17g}" for v in ctrl.tau)
    state_more = state_fields = ""
    if _backward(ctrl):
        state_more = ",\n *   the previous step's mu_c and started (0 until the first step)"
        state_fields = " double mu_c_prev[4]; double started;"
    return f"""/* {p}: the step of quadsyn controller '{art['name']}' ({art['type']}), exported C.
 *
 * Law: {_law(ctrl)},
 * axis j evaluated on the state predicted at t + tau_j from the commands already sent
 * (delay_compensation: {art['delay_compensation']}). Call {p}_step every {P}_PERIOD_S seconds.
 *
 * Inputs (SI units, radians):
 *   x[8]   the state now: x, y, z [m] and psi [rad] in the world frame; u_l, u_m, u_n [m/s]
 *          body-frame velocity; omega [rad/s] yaw rate.
 *   P[16]  P[4*j + i]: component i of the reference pose (x, y, z [m], psi [rad]) at time
 *          t + {P}_DELAY_S[j] (j = 0..3 the axes u_l, u_m, u_n, omega);
 *   dP[16] its first time derivative [m/s, rad/s]; ddP[16] its second [m/s^2, rad/s^2]
 *          (read by the dynamic compensation only).
 * Output:
 *   u[4]   the command mu_ref = (u_l_ref, u_m_ref, u_n_ref [m/s], omega_ref [rad/s]), body frame.
 * State: the last {rows} commands sent (row 0 the latest){state_more}, kept by {p}_step;
 * {p}_init zeroes it (the controller's reset; returns 0); {p}_free releases nothing.
 * {p}_step_flat takes x, P, dP, ddP as one array of {P}_N_IN numbers.
 * Returns 0 on success.
 */
#ifndef {P}_H
#define {P}_H

#define {P}_PERIOD_S {float(ctrl.period):.17g}
#define {P}_N_HIST {rows}
#define {P}_N_IN 56
#define {P}_N_OUT 4
static const double {P}_DELAY_S[4] = {{{tau}}};

typedef struct {{ double hist[{P}_N_HIST * 4];{state_fields} }} {p}_state;

int {p}_init({p}_state *s);
void {p}_free({p}_state *s);
int {p}_step({p}_state *s, const double x[8], const double P[16], const double dP[16],
             const double ddP[16], double u[4]);
int {p}_step_flat({p}_state *s, const double in[{P}_N_IN], double out[{P}_N_OUT]);

#endif
"""


def _source(p: str, sizes: dict, backward: bool = False) -> str:
    P = p.upper()
    f = f"{p}_law"
    args, keep = "", ""
    if backward:                         # the law's own state: previous mu_c, started
        args = (f"\n    arg_{f}[5] = s->mu_c_prev; arg_{f}[6] = &s->started;"
                f" res_{f}[1] = mu_c;")
        keep = ("    memcpy(s->mu_c_prev, mu_c, sizeof(double) * 4);"
                "                      /* for the next step */\n"
                "    s->started = 1.0;\n")
    decl = "    double mu_c[4];\n" if backward else ""
    return f"""#include <string.h>
#include "{f}.h"
#include "{p}.h"

int {p}_init({p}_state *s) {{ memset(s, 0, sizeof *s); return 0; }}

void {p}_free({p}_state *s) {{ (void)s; }}

int {p}_step({p}_state *s, const double x[8], const double P[16], const double dP[16],
             const double ddP[16], double u[4]) {{
{work_decl(f, sizes)}{decl}    int flag;
    arg_{f}[0] = x; arg_{f}[1] = s->hist; arg_{f}[2] = P; arg_{f}[3] = dP; arg_{f}[4] = ddP;
    res_{f}[0] = u;{args}
    flag = {f}(arg_{f}, res_{f}, iw_{f}, w_{f}, 0);
    if (flag) return flag;
{keep}    memmove(s->hist + 4, s->hist, sizeof(double) * 4 * ({P}_N_HIST - 1));   /* shift */
    memcpy(s->hist, u, sizeof(double) * 4);                                 /* row 0: u */
    return 0;
}}

int {p}_step_flat({p}_state *s, const double in[{P}_N_IN], double out[{P}_N_OUT]) {{
    return {p}_step(s, in, in + 8, in + 24, in + 40, out);
}}
"""


def export_baseline(art: dict, ctrl, folder: Path) -> dict:
    """Write the C library of a baseline controller into ``folder``; return what it holds."""
    if ctrl.step_function is None:
        raise RecipeError(f"controller {art['name']}: its model has point-of-interest offsets; "
                          "only the decoupled model (dx = dy = 0) has a C step")
    p = c_prefix(art["name"])
    rows = ctrl.history.shape[0]
    sizes = generate(ctrl.step_function, f"{p}_law", folder)
    (folder / f"{p}.h").write_text(_header(p, art, ctrl, rows))
    (folder / f"{p}.c").write_text(_source(p, sizes, _backward(ctrl)))
    (folder / "Makefile").write_text(makefile(p, [f"{p}.c", f"{p}_law.c"]))
    (folder / "harness.c").write_text(harness(p))
    info = {"prefix": p, "n_in": 56, "n_out": 4, "period_s": float(ctrl.period),
            "delay_s": np.asarray(ctrl.tau).tolist(), "history_rows": rows}
    if hasattr(ctrl, "K3"):
        info["law"] = {"damping": ctrl.damping, "command_derivative": ctrl.command_derivative,
                       "law_model": None if ctrl.law_model is None else
                       {"M": ctrl.law_model[0].tolist(), "C": ctrl.law_model[1].tolist()}}
    return info


def step_inputs(ctrl, t: float, x, ref) -> np.ndarray:
    """The 56 numbers {p}_step_flat takes at time t (what the Python step reads)."""
    P, dP, ddP = ref.eval(t + ctrl.tau)
    return np.concatenate([np.asarray(x, float), np.ravel(P), np.ravel(dP), np.ravel(ddP)])
