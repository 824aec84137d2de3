"""C export of the ``lyapunov_nmpc`` step (``solver: fast``): the whole real-time iteration.

``<p>_step(s, x, ref, u_prev, u, info)`` does what :meth:`LyapunovNMPC.__call__` does with the
``fast`` solver (:mod:`quadsyn.controllers.lyapunov_nmpc_controller`, :mod:`.rti`):

1. ``<p>_step_data`` (CasADi code generation of :func:`.step_functions.build_step_data`): the
   state predicted over the delays, the Lyapunov half-space a'u_0 <= b, the auxiliary input
   u_aux (eq. 25, 29-30 on the predicted state) and the OCP's parameter vector;
2. the box of U_0 (bounds (41), the rate limit (40) from the last command) and the Lyapunov
   bounds (per axis, :meth:`LyapunovNMPC._axis_bounds`, or the summed half-space with its
   relaxation), written by hand in C in the order numpy evaluates them;
3. on a cold start the guess: the auxiliary law flown over the horizon
   (:func:`.warm_start.build_rollout`, generated C) and up to ``warmup_iterations`` Gauss-Newton
   steps until the input moves less than ``warmup_tol``; otherwise one step;
4. each Gauss-Newton step: ``<p>_cond`` (generated C of :func:`.rti.condense`: linearization
   and dense condensing, H_c, g_c, E, e), the rate, Lyapunov and state rows and the bounds of dU,
   DAQP's solve (the vendored DAQP 0.11.0 sources) and the check the Python step makes
   (primal feasible within 1e-6), w + dw;
5. the check of U_0 against its bounds, the fallback to the saturated u_aux (or the last
   command) on a failed solve, the shift of the solution as the next warm start, the history.

The QP is the Python step's QP (a strictly convex QP: one solution). The Python step calls
``daqp.Model`` and starts each QP from the previous working set (:mod:`.rti`); the C step keeps
one DAQP workspace (allocated by ``<p>_init``, set up on a placeholder QP of the same sizes) and
refills it with the new H, A, g and bounds at every QP, with an empty working set, so no step
calls the heap (counted by the harness with wrapped ``malloc``/``free``: refused QPs, failed
solves and equal bound pairs included). CasADi's work arrays are in the state, not on the
stack (the condensing's is tens of thousands of doubles); its scalars stay on the stack.
``deadline: realtime`` (a solve slower than the budget falls back) is the flight computer's to
enforce: the C step has the iteration budget only.

Agreement with the Python step. With the per-axis Lyapunov bounds (the default) the C step gives
the Python step's commands to 6e-14 over 200 steps (10 s) of the Table 2 run (test in
``tests/export/test_export.py``). With ``lyapunov.form: sum`` on the same run the two part by up
to 3.7e-6 at t = 2.5 s: not a different active set (iterations and flags agree at every step),
but the summed form's real-time iteration amplifying rounding in its warm start by about x1.7
per step while omega_ref alternates in sign (the chattering of issue 13): the Python step
itself, with its warm start moved by one ulp at t = 0.7 s, departs from its own commands by
2.6e-6 at t = 2.5 s; both differences fall back to 1e-15 by t = 5.5 s.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np

from ..controllers.nmpc_ocp import build_ocp, u_ref_slice
from ..controllers.rti import condense
from ..controllers.step_functions import build_step_data
from ..controllers.warm_start import build_rollout
from ..errors import RecipeError
from .c_files import c_prefix, generate
from .daqp_copy import DAQP_VERSION, copy_daqp, prefix_daqp
from .harness import Layout, emit, write_test_data

INF = 1e20          # the controller's "no bound"


def nmpc_functions(ctrl) -> tuple[ca.Function, ca.Function, ca.Function, np.ndarray]:
    """The controller's step-data, condensing and roll-out functions (CasADi symbols, as the
    controller compiles them) and the constant rows of its QP (rates, Lyapunov) on U."""
    L = ctrl.layout
    step = build_step_data(ctrl.model, ctrl.predictor, N=ctrl.N, n_hist=L["n_hist"],
                           n_rows=ctrl.history.shape[0], input_cost=ctrl.input_cost,
                           lyapunov=ctrl.aux_gains if ctrl.lyap is not None else None,
                           rho=ctrl.rho if ctrl.lyap is not None else 0.0)
    nlp, layout = build_ocp(ctrl.model, ctrl.spec, sym=ca.MX)
    cond = condense(nlp, layout, "condense")
    roll = build_rollout(ctrl.model, ctrl.h, ctrl.N, L["n_hist"],
                         ctrl.aux_gains[:4] if ctrl.lyap is not None else None, ctrl.u_min,
                         ctrl.u_max, ctrl.du_max)
    w, p, g = nlp["x"], nlp["p"], nlp["g"]
    nX = L["nx"] * (L["N"] + 1)
    rest = g[L["n_gap"]:]
    Jr = ca.Function("Jr", [w, p], [ca.densify(ca.jacobian(rest, w)[:, nX:])])
    return step, cond, roll, Jr(np.zeros(w.shape[0]), np.zeros(p.shape[0])).full()


def sizes(ctrl) -> dict:
    L = ctrl.layout
    nU, nX = 4 * ctrl.N, L["nx"] * (ctrl.N + 1)
    nt = ctrl.sample_dt.shape[0]
    nr = L["n_g"] - L["n_gap"]
    return {"rows": ctrl.history.shape[0], "nt": nt, "n_w": L["n_w"], "n_p": L["n_p"],
            "nU": nU, "nX": nX, "n_hist": L["n_hist"], "nr": nr,
            "nA": nr + ctrl.state_rows.shape[0], "n_in": 8 + 3 * 4 * nt, "n_out": 7}


def _arr(name: str, v, kind: str = "double") -> str:
    v = np.atleast_1d(np.asarray(v)).ravel()
    fmt = (lambda x: f"{float(x):.17g}") if kind == "double" else (lambda x: str(int(x)))
    body = ", ".join(fmt(x) for x in v) if v.size else "0"
    return f"static const {kind} {name}[{max(v.size, 1)}] = {{{body}}};\n"


def _constants(P: str, ctrl, s: dict, Jr: np.ndarray) -> str:
    nX, N = s["nX"], ctrl.N
    sr = ctrl.state_rows
    du = np.full(4, INF) if ctrl.du_max is None else ctrl.du_max
    p = P.lower()
    out = "".join(f"const double {p}_{k}[4] = {{" + ", ".join(f"{float(v):.17g}" for v in a)
                  + "};\n" for k, a in (("u_min", ctrl.u_min), ("u_max", ctrl.u_max)))
    out += _arr(f"{P}_DU_MAX", du)
    out += _arr(f"{P}_JR", Jr)                                         # (nr, nU) row-major
    out += _arr(f"{P}_LBG", ctrl.lbg[-s["nr"]:]) + _arr(f"{P}_UBG", ctrl.ubg[-s["nr"]:])
    out += _arr(f"{P}_LBU", ctrl.lbx[nX:]) + _arr(f"{P}_UBU", ctrl.ubx[nX:])
    out += _arr(f"{P}_SROWS", sr, "int")
    out += _arr(f"{P}_SLB", ctrl.lbx[sr]) + _arr(f"{P}_SUB", ctrl.ubx[sr])
    if ctrl.lyap is not None:
        k1, k2, k3, k4, G = ctrl.aux_gains
        out += _arr(f"{P}_K3", k3) + _arr(f"{P}_K4", k4) + _arr(f"{P}_GAMMA", G)
        out += _arr(f"{P}_M", ctrl.m_diagonal)
        out += f"static const double {P}_RHO = {ctrl.rho:.17g};\n"
        out += f"static const double {P}_T = {float(ctrl.period):.17g};\n"
    varying = int(ctrl.hessian_varying)
    out += f"#define {P}_REFRESH {int(ctrl.hessian_refresh)}\n#define {P}_VARYING {varying}\n"
    out += (f"#define {P}_NS {sr.shape[0]}\n#define {P}_WARMUP {int(ctrl.warmup)}\n"
            f"static const double {P}_WARMUP_TOL = {ctrl.warmup_tol:.17g};\n"
            f"#define {P}_SHIFT {int(ctrl.shift)}\n#define {P}_UREF0 "
            f"{u_ref_slice(ctrl.layout).start}\n#define {P}_N {N}\n")
    return out


def _lyapunov_c(P: str, ctrl) -> str:
    """The bounds of U_0 from the box and the Lyapunov condition (numpy's evaluation order)."""
    if ctrl.lyap is None:
        return ("    for (j = 0; j < 4; j++) { lo0[j] = lo[j]; hi0[j] = hi[j]; }\n"
                f"    ubg_l = {P}_UBG[{P}_NR - 1];\n")
    if ctrl.lyap_form == "per_axis":
        return f"""    for (j = 0; j < 4; j++) {{                       /* _axis_bounds */
        double mt = -s->a[j] * {P}_M[j] / {P}_GAMMA[j], g_aux, D, S, lo_j, hi_j, first;
        g_aux = -{P}_K4[j] * tanh({P}_K3[j] * mt / {P}_K4[j]);   /* mu_tilde_dot_j(u_aux) */
        D = mt + {P}_T * g_aux;                              /* mu_tilde_j(T; u_aux) */
        S = sqrt((1.0 - {P}_RHO) * D * D + {P}_RHO * mt * mt);
        lo_j = s->u_aux[j] + {P}_M[j] / {P}_T * (D - S);     /* over the hold */
        hi_j = s->u_aux[j] + {P}_M[j] / {P}_T * (D + S);
        first = s->u_aux[j] + {P}_RHO * {P}_M[j] * g_aux;     /* at the instant */
        if (s->a[j] > 1e-12) hi_j = fmin(hi_j, first);
        if (s->a[j] < -1e-12) lo_j = fmax(lo_j, first);
        if (u_sat[j] < lo_j - 1e-12 || u_sat[j] > hi_j + 1e-12) *relaxed = 1;
        lo0[j] = fmax(lo[j], fmin(lo_j, u_sat[j]));
        hi0[j] = fmin(hi[j], fmax(hi_j, u_sat[j]));
    }}
    ubg_l = {P}_INF;                                      /* the summed row is not used */
"""
    return """    for (j = 0; j < 4; j++) { lo0[j] = lo[j]; hi0[j] = hi[j]; }
    b = s->b;
    for (j = 0, sat = 0; j < 4; j++) if (fabs(u_sat[j] - s->u_aux[j]) > 1e-9) sat = 1;
    au = s->a[0] * u_sat[0] + s->a[1] * u_sat[1] + s->a[2] * u_sat[2] + s->a[3] * u_sat[3];
    if (sat && au > b) {                 /* keep u_aux (saturated) feasible */
        b = au + 1e-9 * (1.0 + fabs(b));
        *relaxed = 1;
    }
    ubg_l = b;
"""


def _source(p: str, ctrl, s: dict, sd: dict, cd: dict, rd: dict, Jr) -> str:
    P = p.upper()
    dts = ", ".join(f"{v:.17g}" for v in ctrl.sample_dt)
    f1, f2, f3 = f"{p}_data", f"{p}_cond", f"{p}_roll"
    lyap = ctrl.lyap is not None
    sum_check = ""
    if lyap and ctrl.lyap_form == "sum":
        sum_check = ("    if (ok) ok = s->a[0] * u0[0] + s->a[1] * u0[1] + s->a[2] * u0[2] + "
                     "s->a[3] * u0[3]\n              <= ubg_l + 1e-6 * (1.0 + fabs(ubg_l));\n")
    fallback = ("for (j = 0; j < 4; j++) u[j] = u_sat[j];" if lyap else
                "for (j = 0; j < 4; j++) u[j] = clip(s->hist[j], lo[j], hi[j]);")
    return f"""#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "api.h"
#include "utils.h"
#include "{f1}.h"
#include "{f2}.h"
#include "{f3}.h"
#include "{p}.h"

#define {P}_INF 1e20                 /* the controller's "no bound" (DAQP's is 1e30) */
#define {P}_NR {s['nr']}
#define {P}_NA {s['nA']}
#define {P}_NQ ({P}_N_U + {P}_NA)
{_constants(P, ctrl, s, Jr)}
static double clip(double v, double lo, double hi) {{ return v < lo ? lo : (v > hi ? hi : v); }}

/* the state's work arrays hold the generated code's (casadi_int is long long there) */
typedef char {p}_check_iw[sizeof(casadi_int) == sizeof(long long) ? 1 : -1];

const double {p}_ref_dt_s[{P}_N_REF] = {{{dts}}};

int {p}_init({p}_state *s) {{
    int i, flag;
    memset(s, 0, sizeof *s);
    s->hcold = 1;
    daqp_default_settings(&s->settings);                    /* DAQP's default settings */
    s->settings.primal_tol = 1e-9;                  /* as the Python step's QP (rti.py) */
    s->work.settings = &s->settings;
    /* DAQP's workspace, allocated here for every later QP (each refills it in place): set up
       on a placeholder of the QP's sizes (H = I, A = 0, no bounds) */
    for (i = 0; i < {P}_N_U; i++) s->H[i * {P}_N_U + i] = 1.0;
    for (i = 0; i < {P}_NQ; i++) {{
        s->bu[i] = 1e30;
        s->bl[i] = -1e30;
    }}
    s->qp.n = {P}_N_U; s->qp.m = {P}_NQ; s->qp.ms = {P}_N_U;
    s->qp.H = s->H; s->qp.f = s->g; s->qp.A = s->A;
    s->qp.bupper = s->bu; s->qp.blower = s->bl; s->qp.sense = s->sense;
    s->qp.break_points = NULL; s->qp.nh = 0; s->qp.problem_type = 0;
    flag = setup_daqp_main(&s->qp, &s->work, NULL, 0);
    s->work.settings = &s->settings;    /* a failed setup has freed all but the settings */
    if (flag < 0) return {P}_ERROR;
    s->has_model = 1;
    return {P}_OK;
}}

void {p}_free({p}_state *s) {{
    s->work.settings = NULL;                                /* not DAQP's to free */
    if (s->has_model) {{
        free_daqp_workspace(&s->work);
        free_daqp_ldp(&s->work);
    }}
    s->has_model = 0;
}}

int {p}_step_data({p}_state *s, const double *x, const double *hist, const double *P,
                  const double *dP, const double *ddP, double *params, double *b,
                  double *u_aux, double *a) {{
    const casadi_real *arg_{f1}[{sd['arg']}];
    casadi_real *res_{f1}[{sd['res']}];
    arg_{f1}[0] = x; arg_{f1}[1] = hist; arg_{f1}[2] = P; arg_{f1}[3] = dP;
    arg_{f1}[4] = ddP;
    res_{f1}[0] = params; res_{f1}[1] = b; res_{f1}[2] = u_aux; res_{f1}[3] = a;
    return {f1}(arg_{f1}, res_{f1}, (casadi_int *)s->iw, s->cw, 0);
}}

int {p}_condense({p}_state *s, const double *w, const double *params, double *H, double *g,
                 double *E, double *e) {{
    const casadi_real *arg_{f2}[{cd['arg']}];
    casadi_real *res_{f2}[{cd['res']}];
    arg_{f2}[0] = w; arg_{f2}[1] = params;
    res_{f2}[0] = H; res_{f2}[1] = g; res_{f2}[2] = E; res_{f2}[3] = e;
    return {f2}(arg_{f2}, res_{f2}, (casadi_int *)s->iw, s->cw, 0);
}}

static int {p}_rollout({p}_state *s, const double *x, const double *hist, const double *P,
                       const double *dP, const double *ddP, const double *u_ff, double *w) {{
    const casadi_real *arg_{f3}[{rd['arg']}];
    casadi_real *res_{f3}[{rd['res']}];
    arg_{f3}[0] = x; arg_{f3}[1] = hist; arg_{f3}[2] = P; arg_{f3}[3] = dP;
    arg_{f3}[4] = ddP; arg_{f3}[5] = u_ff;
    res_{f3}[0] = w;
    return {f3}(arg_{f3}, res_{f3}, (casadi_int *)s->iw, s->cw, 0);
}}

/* One Gauss-Newton step at s->w into s->wn (CondensedRti.step); 1 if the QP's solution is
   primal feasible within 1e-6 */
static int {p}_gn_step({p}_state *s, const double *lbu, const double *ubu, double ubg_l) {{
    const int nU = {P}_N_U, nX = {P}_N_X, nq = {P}_NQ;
    const double *U = s->w + nX;
    double rest, viol = -INFINITY, v;
    int i, j, flag;
    DAQPResult res;
    /* H_c afresh on a cold start, with moving rows, or every {P}_REFRESH-th step; kept
       in between (CondensedRti's hessian_refresh; g, E and e are always this step's) */
    int full = s->hcold || {P}_VARYING || s->age >= {P}_REFRESH;
    if ({p}_condense(s, s->w, s->params, s->H, s->g, s->E, s->e)) return 0;
    if (full) memcpy(s->Hk, s->H, sizeof s->H);
    else memcpy(s->H, s->Hk, sizeof s->H);
    for (i = 0; i < {P}_NR; i++) {{           /* rate rows (constant) and the Lyapunov row */
        for (j = 0; j < nU; j++) s->A[i * nU + j] = {P}_JR[i * nU + j];
        if (i == {P}_NR - 1)
            for (j = 0; j < 4; j++) s->A[i * nU + j] = s->a[j];
        for (rest = 0, j = 0; j < nU; j++) rest += s->A[i * nU + j] * U[j];
        if (i < 4) rest -= s->hist[i];                        /* U_0 - u_prev */
        s->bl[nU + i] = {P}_LBG[i] - rest;
        s->bu[nU + i] = (i == {P}_NR - 1 ? ubg_l : {P}_UBG[i]) - rest;
    }}
    for (i = 0; i < {P}_NS; i++) {{           /* bounded states: rows E_r dU */
        int r = {P}_SROWS[i];
        for (j = 0; j < nU; j++) s->A[({P}_NR + i) * nU + j] = s->E[j * nX + r];
        v = s->w[r] + s->e[r];
        s->bl[nU + {P}_NR + i] = {P}_SLB[i] - v;
        s->bu[nU + {P}_NR + i] = {P}_SUB[i] - v;
    }}
    for (j = 0; j < nU; j++) {{
        s->bl[j] = lbu[j] - U[j];
        s->bu[j] = ubu[j] - U[j];
    }}
    for (i = 0; i < nq; i++) s->sense[i] = s->bl[i] == s->bu[i] ? 5 : 0;   /* equality */
    /* refill the workspace init allocated: new H, A, g, bounds, no active set */
    flag = daqp_update_ldp(DAQP_UPDATE_Rinv | DAQP_UPDATE_M | DAQP_UPDATE_v | DAQP_UPDATE_d |
                           DAQP_UPDATE_sense, &s->work, &s->qp);
    if (flag < 0) return 0;             /* refused (e.g. an infeasible zero row): DAQP keeps
                                           the update pending and redoes it next */
    s->hcold = 0;
    s->age = full ? 1 : s->age + 1;
    memset(&res, 0, sizeof res);
    res.x = s->dU;
    res.lam = s->lam;
    daqp_solve(&res, &s->work);
    s->qp_iters += res.iter;
    for (i = 0; i < {P}_NA; i++) {{                   /* primal feasibility of the answer */
        for (v = 0, j = 0; j < nU; j++) v += s->A[i * nU + j] * s->dU[j];
        viol = fmax(viol, fmax(s->bl[nU + i] - v, v - s->bu[nU + i]));
    }}
    for (j = 0; j < nU; j++) {{
        if (!isfinite(s->dU[j])) return 0;
        viol = fmax(viol, fmax(s->bl[j] - s->dU[j], s->dU[j] - s->bu[j]));
    }}
    if (!(viol <= 1e-6)) return 0;
    for (i = 0; i < nX; i++) {{                        /* dX = E dU + e */
        for (v = 0, j = 0; j < nU; j++) v += s->E[j * nX + i] * s->dU[j];
        s->wn[i] = s->w[i] + v + s->e[i];
    }}
    for (j = 0; j < nU; j++) s->wn[nX + j] = U[j] + s->dU[j];
    return 1;
}}

int {p}_step({p}_state *s, const double x[{P}_NX], const double ref[{P}_REF_LEN],
             const double u_prev[{P}_NU], double u[{P}_NU], {p}_info *info) {{
    const int nX = {P}_N_X, nU = {P}_N_U, q = {P}_SHIFT;
    const double *P = ref, *dP = ref + 4 * {P}_N_REF, *ddP = ref + 8 * {P}_N_REF;
    double lo[4], hi[4], lo0[4], hi0[4], u_sat[4], lbu[{P}_N_U], ubu[{P}_N_U], ubg_l;
    double b, au, moved, *u0;
    int i, j, k, n, sat, ok = 1, iters = 0, relaxed_v = 0, *relaxed = &relaxed_v;
    {p}_info local;
    (void)b; (void)au; (void)sat; (void)u_sat;
    if (!info) info = &local;
    info->gn_iterations = info->qp_iterations = info->lyapunov_relaxed = 0;
    if (!s->has_model) return {P}_ERROR;                     /* init failed or not called */
    if (!s->primed) {{                /* the command held before: the whole history */
        for (k = 0; k < {P}_N_HIST; k++) memcpy(s->hist + 4 * k, u_prev, 4 * sizeof(double));
        s->primed = 1;
    }} else {{                         /* u_prev held over the last period: q rows of h */
        memmove(s->hist + 4 * q, s->hist, sizeof(double) * 4 * ({P}_N_HIST - q));
        for (k = 0; k < q; k++) memcpy(s->hist + 4 * k, u_prev, 4 * sizeof(double));
    }}
    if ({p}_step_data(s, x, s->hist, P, dP, ddP, s->params, &s->b, s->u_aux, s->a))
        return {P}_ERROR;
    for (j = 0; j < 4; j++) {{                                  /* _box */
        lo[j] = fmax({p}_u_min[j], s->hist[j] - {P}_DU_MAX[j]);
        hi[j] = fmin({p}_u_max[j], s->hist[j] + {P}_DU_MAX[j]);
        u_sat[j] = clip(s->u_aux[j], lo[j], hi[j]);
    }}
{_lyapunov_c(P, ctrl)}    for (j = 0; j < nU; j++) {{ lbu[j] = {P}_LBU[j]; ubu[j] = {P}_UBU[j]; }}
    for (j = 0; j < 4; j++) {{
        lbu[j] = fmax({p}_u_min[j], lo0[j]);
        ubu[j] = fmin({p}_u_max[j], hi0[j]);
    }}
    s->qp_iters = 0;
    n = s->warm ? 1 : {P}_WARMUP;
    if (!s->warm) {{                       /* cold: the auxiliary law flown over the horizon */
        if ({p}_rollout(s, x, s->hist, P, dP, ddP, s->params + {P}_UREF0, s->w))
            return {P}_ERROR;
    }}
    for (i = 0; i < n; i++) {{
        iters = i + 1;
        if (!{p}_gn_step(s, lbu, ubu, ubg_l)) {{ ok = 0; break; }}
        for (moved = 0, j = nX; j < nX + nU; j++) moved = fmax(moved, fabs(s->wn[j] - s->w[j]));
        memcpy(s->w, s->wn, sizeof s->w);
        if (n > 1 && moved < {P}_WARMUP_TOL) break;
    }}
    u0 = s->w + nX;
    if (ok) {{
        for (i = 0; i < {P}_N_W; i++) if (!isfinite(s->w[i])) ok = 0;
        for (j = 0; j < 4; j++) if (u0[j] < lo0[j] - 1e-6 || u0[j] > hi0[j] + 1e-6) ok = 0;
    }}
{sum_check}    if (!ok) {{                         /* fall back, re-initialize next step */
        {fallback}
        s->warm = 0;
        s->hcold = 1;
    }} else {{
        for (j = 0; j < 4; j++) u[j] = clip(u0[j], lo0[j], hi0[j]);
        /* the warm start: the solution moved q nodes ahead, the last node repeated */
        memcpy(s->wn, s->w + q * 8, sizeof(double) * (nX - q * 8));
        for (k = 0; k < q; k++) memcpy(s->wn + nX - (q - k) * 8, s->w + nX - 8, 8 * sizeof(double));
        memcpy(s->wn + nX, s->w + nX + q * 4, sizeof(double) * (nU - q * 4));
        for (k = 0; k < q; k++) memcpy(s->wn + nX + nU - (q - k) * 4, s->w + nX + nU - 4,
                                       4 * sizeof(double));
        memcpy(s->w, s->wn, sizeof s->w);
        s->warm = 1;
    }}
    info->gn_iterations = iters;
    info->qp_iterations = s->qp_iters;
    info->lyapunov_relaxed = relaxed_v;
    return ok ? {P}_OK : {P}_FALLBACK;
}}
"""


def _header(p, art, ctrl, s, work: int, iwork: int) -> str:
    P = p.upper()
    lyap = "none" if ctrl.lyap is None else ctrl.lyap_form
    nt = s["nt"]
    return f"""/* {p}: the step of quadsyn controller '{art['name']}' (lyapunov_nmpc, solver fast:
 * one condensed Gauss-Newton step per control step, N = {ctrl.N} intervals of {ctrl.h:.6g} s,
 * Lyapunov condition: {lyap}), exported C with DAQP {DAQP_VERSION}.
 * Call {p}_step every {P}_PERIOD_S seconds; {p}_init before the first step (it allocates
 * DAQP's workspace; to reset: {p}_free then {p}_init), {p}_free after the last.
 *
 * int {p}_step(s, x, ref, u_prev, u, info): inputs (SI units, radians)
 *   x[{P}_NX]        the state now: x, y, z [m], psi [rad] (world frame); u_l, u_m, u_n [m/s]
 *                    body-frame velocity, omega [rad/s] yaw rate;
 *   ref[{P}_REF_LEN] the reference window: ref[{P}_REF(k, i, c)] is component c (x, y, z [m],
 *                    psi [rad]) of the reference pose's k-th time derivative (k = 0 pose, 1
 *                    [m/s, rad/s], 2 [m/s^2, rad/s^2]) at t + {p}_ref_dt_s[i],
 *                    i = 0..{nt - 1} (the horizon's nodes and the axes' delays);
 *   u_prev[{P}_NU]   the command applied over the last period: what the previous call
 *                    returned, or what the autopilot sent instead (it enters the delay
 *                    prediction and the rate limit). At the first step after {p}_init it is
 *                    taken as the command held before (the whole history is set to it): 0
 *                    starts as the Python controller's reset does.
 * Outputs:
 *   u[{P}_NU]    the command mu_ref = (u_l_ref, u_m_ref, u_n_ref [m/s], omega_ref [rad/s]),
 *                body frame, within [{p}_u_min, {p}_u_max] (same units);
 *   info (may be NULL): Gauss-Newton iterations this step, DAQP iterations (summed), and
 *                lyapunov_relaxed (1: the Lyapunov bound was relaxed to keep the saturated
 *                auxiliary input feasible).
 * Returns {P}_OK, {P}_FALLBACK (the solve failed: u is the saturated auxiliary input, or the
 * last command clipped; the next step starts cold) or {P}_ERROR (a generated function failed,
 * or {p}_init did not succeed).
 * Memory: the state holds the commands applied ({P}_N_HIST rows on the grid h), the warm
 * start, every work array (CasADi's included) and DAQP's workspace, which {p}_init allocates
 * and {p}_free releases; a step makes no heap call (failed solves and equal bound pairs
 * included). Keep the state static: it is sizeof({p}_state) bytes. The generated functions
 * keep their scalars on the stack (kilobytes for the condensing: size the flight task's stack
 * with the compiler's -fstack-usage).
 */
#ifndef {P}_H
#define {P}_H

#include "api.h"

#ifdef __cplusplus
extern "C" {{
#endif

#define {P}_NX 8                  /* state */
#define {P}_NU 4                  /* command */
#define {P}_N {ctrl.N}                  /* prediction horizon [intervals of {ctrl.h:.6g} s] */
#define {P}_N_REF {nt}              /* reference samples in the window */
#define {P}_REF_LEN (3 * {P}_N_REF * 4)
#define {P}_REF(k, i, c) ((((k) * {P}_N_REF) + (i)) * 4 + (c))
#define {P}_PERIOD_S {float(ctrl.period):.17g}
#define {P}_OK 0                  /* status codes ({p}_step's return) */
#define {P}_FALLBACK 2
#define {P}_ERROR (-1)
#define {P}_N_HIST {s['rows']}
#define {P}_N_W {s['n_w']}
#define {P}_N_P {s['n_p']}
#define {P}_N_U {s['nU']}
#define {P}_N_X {s['nX']}
#define {P}_N_A {s['nA']}
#define {P}_CW_LEN {work}
#define {P}_IW_LEN {iwork}

extern const double {p}_ref_dt_s[{P}_N_REF];   /* [s] */
extern const double {p}_u_min[{P}_NU], {p}_u_max[{P}_NU];   /* the command's bounds */

typedef struct {{
    int gn_iterations, qp_iterations, lyapunov_relaxed;
}} {p}_info;

typedef struct {{
    double hist[{P}_N_HIST * 4];                 /* commands applied, row 0 the latest */
    double w[{P}_N_W], wn[{P}_N_W];              /* linearization point (warm start), next */
    int primed, warm, has_model, qp_iters, hcold, age;   /* hcold: condense H_c next */
    DAQPSettings settings;
    double params[{P}_N_P], b, u_aux[4], a[4];
    double H[{P}_N_U * {P}_N_U], Hk[{P}_N_U * {P}_N_U];   /* H_c: this step's, the kept one */
    double g[{P}_N_U], E[{P}_N_X * {P}_N_U], e[{P}_N_X];
    double A[{P}_N_A * {P}_N_U], bu[{P}_N_U + {P}_N_A], bl[{P}_N_U + {P}_N_A];
    double dU[{P}_N_U], lam[{P}_N_U + {P}_N_A];
    int sense[{P}_N_U + {P}_N_A];
    double cw[{P}_CW_LEN];                       /* the generated functions' work */
    long long iw[{P}_IW_LEN];
    DAQPWorkspace work;
    DAQPProblem qp;
}} {p}_state;

int {p}_init({p}_state *s);
void {p}_free({p}_state *s);
int {p}_step({p}_state *s, const double x[{P}_NX], const double ref[{P}_REF_LEN],
             const double u_prev[{P}_NU], double u[{P}_NU], {p}_info *info);
int {p}_step_data({p}_state *s, const double *x, const double *hist, const double *P,
                  const double *dP, const double *ddP, double *params, double *b,
                  double *u_aux, double *a);
int {p}_condense({p}_state *s, const double *w, const double *params, double *H, double *g,
                 double *E, double *e);

#ifdef __cplusplus
}}
#endif

#endif
"""


def export_nmpc(art: dict, ctrl, folder: Path) -> dict:
    if ctrl.solver_kind != "fast":
        raise RecipeError(f"controller {art['name']}: solver {ctrl.solver_kind!r} has no C "
                          "export; the C step is the real-time iteration (solver: fast)")
    if ctrl.cold_start != "rollout":
        raise RecipeError(f"controller {art['name']}: cold_start {ctrl.cold_start!r} has no C "
                          "export (rollout has)")
    p = c_prefix(art["name"])
    step, cond, roll, Jr = nmpc_functions(ctrl)
    sd = generate(step, f"{p}_data", folder)
    cd = generate(cond, f"{p}_cond", folder)
    rd = generate(roll, f"{p}_roll", folder)
    s = sizes(ctrl)
    work = max(d["w"] for d in (sd, cd, rd)) + 1          # the three run one after the other
    iwork = max(d["iw"] for d in (sd, cd, rd)) + 1
    (folder / f"{p}.h").write_text(prefix_daqp(_header(p, art, ctrl, s, work, iwork), p,
                                               "daqp/"))
    (folder / f"{p}.c").write_text(prefix_daqp(_source(p, ctrl, s, sd, cd, rd, Jr), p, "daqp/"))
    daqp = copy_daqp(folder, p)
    lay = layout(p, s["nt"])
    inputs, outputs = record(ctrl)
    steps = write_test_data(folder, inputs, outputs)
    files = [f"{p}.h", f"{p}.c"] + [f"{p}_{f}.{e}" for f in ("data", "cond", "roll")
                                    for e in ("c", "h")]
    emit(folder, lay, files, daqp["sources"], title=f"lyapunov_nmpc controller '{art['name']}'",
         recorded=f"{steps} steps of {ctrl.period:g} s of the controller flying its own model "
                  "from hover at (0, 0, 1) m along the paper's Table 2 Lissajous, cold start "
                  "included")
    return {"prefix": p, "nx": 8, "nu": 4, "n": int(ctrl.N), "n_ref": s["nt"],
            "ref_len": 12 * s["nt"], "period_s": float(ctrl.period),
            "sample_dt": np.asarray(ctrl.sample_dt).tolist(), **{k: s[k] for k in s},
            "work_doubles": work, "qp_solver": {"name": "daqp", **daqp}, "test_steps": steps,
            "not_exported": "deadline: realtime (the fallback on a late solve): the C step "
                            "keeps the iteration budget; the flight computer times it"}


def layout(p: str, nt: int) -> Layout:
    """The harness's and the example's view of an NMPC step."""
    P = p.upper()
    return Layout(
        prefix=p, inputs=8 + 12 * nt + 4, n_real=4, n_exact=2, n_info=1,
        call=f"""    {p}_info info;
    st = {p}_step(&s, in, in + {P}_NX, in + {P}_NX + {P}_REF_LEN, out, &info);
    out[4] = st;
    out[5] = info.lyapunov_relaxed;
    out[6] = info.gn_iterations;""",
        example=f"""        for (i = 0; i < {P}_N_REF; i++) {{     // hold 1 m ahead, 1 m up
            ref[{P}_REF(0, i, 0)] = 1.0;
            ref[{P}_REF(0, i, 2)] = 1.0;
        }}""",
        example_call=f"        st = {p}_step(&state_, x, ref, u_prev, u, nullptr);",
        columns=("u_l_ref", "u_m_ref", "u_n_ref", "omega_ref", "status", "lyapunov_relaxed",
                 "gn_iterations"))


def step_inputs(ctrl, t, x, ref) -> np.ndarray:
    """The step's inputs at t (x, the reference window, u_prev) as the Python step reads them
    (u_prev: the command it returned last, zeros before the first)."""
    P, dP, ddP = ref.eval(t + ctrl.sample_dt)
    return np.concatenate([np.asarray(x, float), np.ravel(P), np.ravel(dP), np.ravel(ddP),
                           ctrl.history[0]])


FALLBACK = 2        # {P}_FALLBACK


def step_outputs(ctrl, u) -> np.ndarray:
    """The harness's output line of the Python step just taken."""
    d = ctrl.diagnostics
    return np.concatenate([np.asarray(u, float), [FALLBACK * float(d["fallback"]),
                                                  float(d["lyapunov_relaxed"]),
                                                  d["iterations"]]])


RECORD_S = 2.0


def record(ctrl) -> tuple[np.ndarray, np.ndarray]:
    """The export's test data: the steps of a closed-loop run of the Python controller on its
    own model along Table 2 (as the baseline exports)."""
    from ..sim.closed_loop import simulate
    from ..sim.references import Lissajous
    from .baseline import TABLE2
    from .record import Recorder
    rec = Recorder(ctrl, step_inputs, step_outputs)
    simulate(ctrl.model, rec, Lissajous(*TABLE2), np.array([0, 0, 1.0, 0, 0, 0, 0, 0]),
             RECORD_S, 0.01)
    ctrl.reset()
    return np.array(rec.rows_in), np.array(rec.rows_out)
