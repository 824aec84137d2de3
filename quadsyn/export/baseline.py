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
from .c_files import c_prefix, generate
from .harness import Layout, emit, write_test_data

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
    state_more = state_fields = ""
    if _backward(ctrl):
        state_more = ",\n *   the previous step's mu_c and started (0 until the first step)"
        state_fields = "\n    double mu_c_prev[4], started;           /* the law's own state */"
    return f"""/* {p}: the step of quadsyn controller '{art['name']}' ({art['type']}), exported C.
 *
 * Law: {_law(ctrl)},
 * axis j evaluated on the state predicted at t + tau_j from the commands already applied
 * (delay_compensation: {art['delay_compensation']}). Call {p}_step every {P}_PERIOD_S seconds.
 *
 * int {p}_step(s, x, ref, u_prev, u): inputs (SI units, radians)
 *   x[{P}_NX]        the state now: x, y, z [m] and psi [rad] in the world frame; u_l, u_m,
 *                    u_n [m/s] body-frame velocity; omega [rad/s] yaw rate;
 *   ref[{P}_REF_LEN] the reference window: ref[{P}_REF(k, j, c)] is component c (x, y, z [m],
 *                    psi [rad]) of the reference pose's k-th time derivative (k = 0 pose, 1
 *                    [m/s, rad/s], 2 [m/s^2, rad/s^2]; k = 2 read by the dynamic compensation
 *                    only) at t + {p}_ref_dt_s[j], j = 0..3 the axes u_l, u_m, u_n, omega (each
 *                    axis' delay tau_j);
 *   u_prev[{P}_NU]   the command applied over the last period: what the previous call
 *                    returned, or what the autopilot sent instead. At the first step after
 *                    {p}_init it is taken as the command held before (every row of the history
 *                    is set to it): 0 starts as the Python controller's reset does.
 * Output:
 *   u[{P}_NU]        the command mu_ref = (u_l_ref, u_m_ref, u_n_ref [m/s], omega_ref [rad/s]),
 *                    body frame.
 * Returns {P}_OK, or {P}_ERROR if the generated law failed (u then unspecified).
 * State: the last {P}_N_HIST commands applied (row 0 the latest){state_more}, and the
 * generated code's work arrays (no heap, no large stack array); {p}_init clears it (the
 * controller's reset; returns {P}_OK), {p}_free releases nothing (no heap is used).
 */
#ifndef {P}_H
#define {P}_H

#ifdef __cplusplus
extern "C" {{
#endif

#define {P}_NX 8                  /* state */
#define {P}_NU 4                  /* command */
#define {P}_N 0                   /* prediction horizon [periods]: a law, none */
#define {P}_N_REF 4               /* reference samples in the window (one per axis) */
#define {P}_REF_LEN (3 * {P}_N_REF * 4)
#define {P}_REF(k, j, c) ((((k) * {P}_N_REF) + (j)) * 4 + (c))
#define {P}_PERIOD_S {float(ctrl.period):.17g}
#define {P}_N_HIST {rows}
#define {P}_OK 0                  /* status codes ({p}_step's return) */
#define {P}_ERROR (-1)

extern const double {p}_ref_dt_s[{P}_N_REF];   /* the axes' delays tau_j [s] */

typedef struct {{
    double hist[{P}_N_HIST * 4];{state_fields}
    int primed;                               /* 0 until the first step */
    double w[{P}_W_LEN];                  /* the generated code's work */
    long long iw[{P}_IW_LEN];
}} {p}_state;

int {p}_init({p}_state *s);
void {p}_free({p}_state *s);
int {p}_step({p}_state *s, const double x[{P}_NX], const double ref[{P}_REF_LEN],
             const double u_prev[{P}_NU], double u[{P}_NU]);

#ifdef __cplusplus
}}
#endif

#endif
"""


def _source(p: str, ctrl, sizes: dict, backward: bool = False) -> str:
    P = p.upper()
    f = f"{p}_law"
    tau = ", ".join(f"{v:.17g}" for v in ctrl.tau)
    args, keep = "", ""
    if backward:                         # the law's own state: previous mu_c, started
        args = "\n    arg[5] = s->mu_c_prev; arg[6] = &s->started; res[1] = mu_c;"
        keep = ("    memcpy(s->mu_c_prev, mu_c, sizeof(double) * 4);"
                "                      /* for the next step */\n"
                "    s->started = 1.0;\n")
    decl = "    double mu_c[4];\n" if backward else ""
    return f"""#include <string.h>
#include "{f}.h"
#include "{p}.h"

/* the state's work arrays hold the generated code's (casadi_int is long long there) */
typedef char {p}_check_iw[sizeof(casadi_int) == sizeof(long long) ? 1 : -1];

const double {p}_ref_dt_s[{P}_N_REF] = {{{tau}}};

int {p}_init({p}_state *s) {{ memset(s, 0, sizeof *s); return {P}_OK; }}

void {p}_free({p}_state *s) {{ (void)s; }}

int {p}_step({p}_state *s, const double x[{P}_NX], const double ref[{P}_REF_LEN],
             const double u_prev[{P}_NU], double u[{P}_NU]) {{
    const casadi_real *arg[{sizes['arg']}];
    casadi_real *res[{sizes['res']}];
{decl}    int i;
    if (!s->primed) {{                    /* the command held before: the whole history */
        for (i = 0; i < {P}_N_HIST; i++) memcpy(s->hist + 4 * i, u_prev, sizeof(double) * 4);
        s->primed = 1;
    }} else {{
        memmove(s->hist + 4, s->hist, sizeof(double) * 4 * ({P}_N_HIST - 1));   /* shift */
        memcpy(s->hist, u_prev, sizeof(double) * 4);                            /* row 0 */
    }}
    arg[0] = x; arg[1] = s->hist; arg[2] = ref; arg[3] = ref + 4 * {P}_N_REF;
    arg[4] = ref + 8 * {P}_N_REF;
    res[0] = u;{args}
    if ({f}(arg, res, (casadi_int *)s->iw, s->w, 0)) return {P}_ERROR;
{keep}    return {P}_OK;
}}
"""


def layout(p: str) -> Layout:
    """The harness's and the example's view of a baseline step."""
    P = p.upper()
    return Layout(
        prefix=p, inputs=8 + 48 + 4, n_real=4, n_exact=1, n_info=0,
        call=f"    st = {p}_step(&s, in, in + {P}_NX, in + {P}_NX + {P}_REF_LEN, out);\n"
             "    out[4] = st;",
        example=f"""        for (i = 0; i < {P}_N_REF; i++) {{     // hold 1 m ahead, 1 m up
            ref[{P}_REF(0, i, 0)] = 1.0;
            ref[{P}_REF(0, i, 2)] = 1.0;
        }}""",
        example_call=f"        st = {p}_step(&state_, x, ref, u_prev, u);",
        columns=("u_l_ref", "u_m_ref", "u_n_ref", "omega_ref", "status"))


def export_baseline(art: dict, ctrl, folder: Path) -> dict:
    """Write the C library of a baseline controller into ``folder``; return what it holds."""
    if ctrl.step_function is None:
        raise RecipeError(f"controller {art['name']}: its model has point-of-interest offsets; "
                          "only the decoupled model (dx = dy = 0) has a C step")
    p = c_prefix(art["name"])
    rows = ctrl.history.shape[0]
    sizes = generate(ctrl.step_function, f"{p}_law", folder)
    P = p.upper()
    header = _header(p, art, ctrl, rows).replace(
        f"#define {P}_N_HIST {rows}\n",
        f"#define {P}_N_HIST {rows}\n#define {P}_W_LEN {sizes['w'] + 1}\n"
        f"#define {P}_IW_LEN {sizes['iw'] + 1}\n")
    (folder / f"{p}.h").write_text(header)
    (folder / f"{p}.c").write_text(_source(p, ctrl, sizes, _backward(ctrl)))
    lay = layout(p)
    steps = write_test_data(folder, *record(ctrl))
    files = [f"{p}.h", f"{p}.c", f"{p}_law.c", f"{p}_law.h"]
    emit(folder, lay, files, [], title=f"{art['type']} controller '{art['name']}'",
         recorded=RECORDED.format(steps=steps, period=ctrl.period))
    info = {"prefix": p, "nx": 8, "nu": 4, "n_ref": 4, "ref_len": 48,
            "period_s": float(ctrl.period), "delay_s": np.asarray(ctrl.tau).tolist(),
            "history_rows": rows, "test_steps": steps}
    if hasattr(ctrl, "K3"):
        info["law"] = {"damping": ctrl.damping, "command_derivative": ctrl.command_derivative,
                       "law_model": None if ctrl.law_model is None else
                       {"M": ctrl.law_model[0].tolist(), "C": ctrl.law_model[1].tolist()}}
    return info


RECORDED = ("{steps} steps of {period:g} s of the controller flying its own model from hover "
            "at (0, 0, 1) m along the paper's Table 2 Lissajous")
TABLE2 = ([3, 3, 1.5, 0.5], [0.4, 0.8, 0.2, 0.3], [3, 0, 8, 0])      # A, w, c per axis
RECORD_S = 4.0


def step_inputs(ctrl, t: float, x, ref, u_prev=None) -> np.ndarray:
    """The numbers {p}_step takes at time t (x, the reference window, u_prev), as the Python
    step reads them (u_prev: the command it returned last, zeros before the first)."""
    P, dP, ddP = ref.eval(t + ctrl.tau)
    u_prev = ctrl.history[0] if u_prev is None else u_prev
    return np.concatenate([np.asarray(x, float), np.ravel(P), np.ravel(dP), np.ravel(ddP),
                           np.asarray(u_prev, float)])


def step_outputs(ctrl, u) -> np.ndarray:
    """The harness's output line of a Python step: u and the status (always OK in Python)."""
    return np.concatenate([np.asarray(u, float), [0.0]])


def record(ctrl) -> tuple[np.ndarray, np.ndarray]:
    """The export's test data: the steps of a closed-loop run of the Python controller."""
    from ..sim.closed_loop import simulate
    from ..sim.references import Lissajous
    from .record import Recorder
    rec = Recorder(ctrl, step_inputs, step_outputs)
    simulate(ctrl.model, rec, Lissajous(*TABLE2), np.array([0, 0, 1.0, 0, 0, 0, 0, 0]),
             RECORD_S, 0.01)
    return np.array(rec.rows_in), np.array(rec.rows_out)
