"""C export of the ``lyapunov_nmpc`` step, as far as it goes without a C QP solver.

Exported (CasADi code generation, the same functions the Python step calls compiled):

- ``<p>_step_data``: (x, hist, P, dP, ddP) -> (params, b, u_aux, a): the state predicted over the
  delays, the Lyapunov half-space a'u_0 <= b and the auxiliary input u_aux (eq. 25, 29-30 on the
  predicted state), the feedforward and the OCP's parameter vector;
- ``<p>_condense``: (w, params) -> (H_c, g_c, E, e): the linearization of the multiple-shooting
  OCP at w and its dense condensing (:func:`quadsyn.controllers.rti.condense`), i.e. the QP
  min 1/2 dU' H_c dU + g_c' dU of one real-time iteration, with dX = E dU + e.

Not exported: the QP solve itself. The installed ``daqp`` wheel ships no C sources, so the
library holds no QP solver; a flight build adds DAQP's C sources (MIT, from its source
distribution) or another dense QP solver, and the step around it (bounds, rate rows, warm start
shift, fallback to u_aux) as in :meth:`quadsyn.controllers.lyapunov_nmpc.LyapunovNMPC.__call__`.
``export.json`` says so under ``not_exported``.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np

from ..controllers.nmpc_ocp import build_ocp
from ..controllers.rti import condense
from ..controllers.step_functions import build_step_data
from .c_files import c_prefix, generate, harness, makefile, work_decl


def nmpc_functions(ctrl) -> tuple[ca.Function, ca.Function]:
    """The controller's step-data and condensing functions, uncompiled (CasADi symbols)."""
    L = ctrl.layout
    step = build_step_data(ctrl.model, ctrl.predictor, N=ctrl.N, n_hist=L["n_hist"],
                           n_rows=ctrl.history.shape[0], input_cost=ctrl.input_cost,
                           lyapunov=ctrl._aux if ctrl.lyap is not None else None,
                           rho=ctrl._rho if ctrl.lyap is not None else 0.0)
    nlp, layout = build_ocp(ctrl.model, ctrl.spec, sym=ca.MX)
    return step, condense(nlp, layout, "condense")


def sizes(ctrl) -> dict:
    L = ctrl.layout
    nU, nX = 4 * ctrl.N, L["nx"] * (ctrl.N + 1)
    nt = ctrl._sample_dt.shape[0]
    return {"rows": ctrl.history.shape[0], "nt": nt, "n_w": L["n_w"], "n_p": L["n_p"],
            "nU": nU, "nX": nX,
            "n_in": 8 + 4 * ctrl.history.shape[0] + 3 * 4 * nt + L["n_w"],
            "n_out": L["n_p"] + 1 + 4 + 4 + nU * nU + nU}


def _header(p, art, ctrl, s) -> str:
    P = p.upper()
    dts = ", ".join(f"{v:.17g}" for v in ctrl._sample_dt)
    return f"""/* {p}: the step data and RTI linearization/condensing of quadsyn controller
 * '{art['name']}' (lyapunov_nmpc, N = {ctrl.N} intervals of {ctrl.h:.6g} s), exported C.
 * NOT INCLUDED: the QP solver (no C QP solver ships with the Python package); see export.json.
 *
 * {p}_step_data(x, hist, P, dP, ddP, params, b, u_aux, a):
 *   x[8]      state: x, y, z [m], psi [rad] (world frame); u_l, u_m, u_n [m/s], omega [rad/s]
 *   hist[{4 * s['rows']}] the last {s['rows']} commands sent, row-major (row 0 the latest),
 *             each (u_l_ref, u_m_ref, u_n_ref [m/s], omega_ref [rad/s])
 *   P, dP, ddP[{4 * s['nt']}] reference pose (x, y, z [m], psi [rad]) and its first and second
 *             time derivatives at t + {P}_SAMPLE_DT[i], i = 0..{s['nt'] - 1}, row-major (n_t x 4)
 *   params[{s['n_p']}] the OCP's parameter vector; b[1], a[4]: the Lyapunov half-space
 *             a' u_0 <= b; u_aux[4] the auxiliary dynamic-compensation input [m/s, rad/s]
 * {p}_condense(w, params, H, g, E, e): at w (states X_0..X_N then inputs U_0..U_N-1,
 *   {s['n_w']} numbers) the QP of one Gauss-Newton step, min 1/2 dU' H dU + g' dU,
 *   H {s['nU']}x{s['nU']} and E {s['nX']}x{s['nU']} column-major, with dX = E dU + e.
 * {p}_step_flat: in = (x, hist, P, dP, ddP, w), out = (params, b, u_aux, a, H, g)
 *   ({P}_N_IN and {P}_N_OUT numbers).
 */
#ifndef {P}_H
#define {P}_H

#define {P}_PERIOD_S {float(ctrl.period):.17g}
#define {P}_N_HIST {s['rows']}
#define {P}_N_T {s['nt']}
#define {P}_N_W {s['n_w']}
#define {P}_N_P {s['n_p']}
#define {P}_N_U {s['nU']}
#define {P}_N_X {s['nX']}
#define {P}_N_IN {s['n_in']}
#define {P}_N_OUT {s['n_out']}
static const double {P}_SAMPLE_DT[{s['nt']}] = {{{dts}}};

typedef struct {{ double E[{P}_N_X * {P}_N_U]; double e[{P}_N_X]; }} {p}_state;

void {p}_init({p}_state *s);
int {p}_step_data(const double *x, const double *hist, const double *P, const double *dP,
                  const double *ddP, double *params, double *b, double *u_aux, double *a);
int {p}_condense(const double *w, const double *params, double *H, double *g, double *E,
                 double *e);
int {p}_step_flat({p}_state *s, const double *in, double *out);

#endif
"""


def _source(p, sd, cd, s) -> str:
    P = p.upper()
    f1, f2 = f"{p}_data", f"{p}_cond"
    return f"""#include <string.h>
#include "{f1}.h"
#include "{f2}.h"
#include "{p}.h"

void {p}_init({p}_state *s) {{ memset(s, 0, sizeof *s); }}

int {p}_step_data(const double *x, const double *hist, const double *P, const double *dP,
                  const double *ddP, double *params, double *b, double *u_aux, double *a) {{
{work_decl(f1, sd)}    arg_{f1}[0] = x; arg_{f1}[1] = hist; arg_{f1}[2] = P; arg_{f1}[3] = dP;
    arg_{f1}[4] = ddP;
    res_{f1}[0] = params; res_{f1}[1] = b; res_{f1}[2] = u_aux; res_{f1}[3] = a;
    return {f1}(arg_{f1}, res_{f1}, iw_{f1}, w_{f1}, 0);
}}

int {p}_condense(const double *w, const double *params, double *H, double *g, double *E,
                 double *e) {{
{work_decl(f2, cd)}    arg_{f2}[0] = w; arg_{f2}[1] = params;
    res_{f2}[0] = H; res_{f2}[1] = g; res_{f2}[2] = E; res_{f2}[3] = e;
    return {f2}(arg_{f2}, res_{f2}, iw_{f2}, w_{f2}, 0);
}}

int {p}_step_flat({p}_state *s, const double *in, double *out) {{
    const double *x = in, *hist = x + 8, *P = hist + 4 * {P}_N_HIST, *dP = P + 4 * {P}_N_T;
    const double *ddP = dP + 4 * {P}_N_T, *w = ddP + 4 * {P}_N_T;
    double *params = out, *b = params + {P}_N_P, *u_aux = b + 1, *a = u_aux + 4;
    double *H = a + 4, *g = H + {P}_N_U * {P}_N_U;
    int flag = {p}_step_data(x, hist, P, dP, ddP, params, b, u_aux, a);
    return flag ? flag : {p}_condense(w, params, H, g, s->E, s->e);
}}
"""


def export_nmpc(art: dict, ctrl, folder: Path) -> dict:
    p = c_prefix(art["name"])
    step, cond = nmpc_functions(ctrl)
    sd = generate(step, f"{p}_data", folder)
    cd = generate(cond, f"{p}_cond", folder)
    s = sizes(ctrl)
    (folder / f"{p}.h").write_text(_header(p, art, ctrl, s))
    (folder / f"{p}.c").write_text(_source(p, sd, cd, s))
    (folder / "Makefile").write_text(makefile(p, [f"{p}.c", f"{p}_data.c", f"{p}_cond.c"]))
    (folder / "harness.c").write_text(harness(p))
    return {"prefix": p, "n_in": s["n_in"], "n_out": s["n_out"], "period_s": float(ctrl.period),
            "sample_dt": np.asarray(ctrl._sample_dt).tolist(), **{k: s[k] for k in s},
            "not_exported": "the QP solve and the step around it (bounds, rate and Lyapunov "
                            "rows, warm-start shift, fallback to u_aux): no C QP solver ships "
                            "with the installed packages (the daqp wheel has no C sources)"}


def step_inputs(ctrl, t, x, ref) -> np.ndarray:
    """The step_flat inputs before the step at t: x, history, reference samples, and the
    linearization point (the warm start, or on a cold start the initial guess)."""
    P, dP, ddP = ref.eval(t + ctrl._sample_dt)
    w = ctrl._w if ctrl._w is not None else ctrl._initial_guess(
        np.asarray(x, float), np.zeros((ctrl.N, 4)))
    return np.concatenate([np.asarray(x, float), ctrl.history.ravel(), np.ravel(P),
                           np.ravel(dP), np.ravel(ddP), w])


def python_outputs(ctrl, step: ca.Function, cond: ca.Function, row: np.ndarray) -> np.ndarray:
    """The step_flat outputs computed in CasADi's virtual machine (the test's reference)."""
    s = sizes(ctrl)
    i = 0
    parts = []
    for n in (8, 4 * s["rows"], 4 * s["nt"], 4 * s["nt"], 4 * s["nt"], s["n_w"]):
        parts.append(row[i:i + n])
        i += n
    x, hist, P, dP, ddP, w = parts
    as_cm = lambda v, r: ca.DM(v.reshape(-1, 4).T) if r else ca.DM(v)   # row-major -> (4, n)
    params, b, u_aux, a = step(as_cm(x, 0), as_cm(hist, 1), as_cm(P, 1), as_cm(dP, 1),
                               as_cm(ddP, 1))
    H, g, _, _ = cond(w, params)
    return np.concatenate([np.ravel(v.full(), order="F") for v in (params, b, u_aux, a, H, g)])
