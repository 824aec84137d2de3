"""C export of ``linear_mpc``: the whole controller step, QP solves included (DAQP in C).

``<p>_step(s, x, ref, u, info)`` does what :meth:`LinearMPC.__call__` does: the four
subsystem states (heading frame) and output references from the plant state and the reference,
per subsystem the steady-state target (the interval of admissible references), the terminal-set
scale, the QP vectors (``<p>_<sub>_qp``), DAQP's solve of the condensed QP, the relaxed solve
without the terminal rows when it fails, the saturated LQR law when that fails too, and the merge
of the four inputs into motor commands. The QP solve mirrors
:class:`quadsyn.controllers.qp_solvers.DaqpQP` call for call on the vendored DAQP 0.11.0 sources
(:mod:`quadsyn.export.c_files`): the workspace is set up once with the constant H and A
(``setup_daqp_main`` in ``<p>_init``, DAQP's default settings), every solve updates the linear
term and the bounds (``daqp_update_ldp``) and starts from the previous working set, a cold solve
(the first, the relaxed one, the one after a failure) clears the working set, and a failed solve
sets the workspace up again: in place, as a fresh setup leaves it (``<p>_<s>_reset``), so no
step calls the heap.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..controllers.motor_design import SUBS
from ..errors import RecipeError
from ..models import rigid_body as rb
from .c_files import c_prefix
from .daqp_copy import DAQP_VERSION, copy_daqp, prefix_daqp
from .harness import Layout, emit, write_test_data


def _arr(name: str, v, const: bool = True) -> str:
    v = np.atleast_1d(np.asarray(v, float)).ravel()
    body = ", ".join(f"{x:.17g}" for x in v) if v.size else "0"
    return f"static {'const ' if const else ''}double {name}[{max(v.size, 1)}] = {{{body}}};\n"


def _sub_data(P: str, s: str, m) -> tuple[str, dict]:
    S = f"{P}_{s.upper()}"
    a, c0, b = m.target_rows
    dims = {"n": m.n, "N": m.N, "nc": m.n_con, "nh": m.hx.size, "nrx": m.PhiX.shape[0],
            "nf": m.hf.size, "nt": a.size}
    macro = {"n": "NS", "N": "NQ", "nc": "NC", "nh": "NH", "nrx": "NRX", "nf": "NF", "nt": "NT"}
    out = "".join(f"#define {S}_{macro[k]} {v}\n" for k, v in dims.items())
    # H and A are handed to DAQP, which takes them as non-const pointers (it never writes them)
    out += _arr(f"{S}_H", m.qp_matrices[0], const=False)
    out += _arr(f"{S}_A", m.qp_matrices[1], const=False) + _arr(f"{S}_K", m.K)
    out += _arr(f"{S}_G2", 2 * m.G) + _arr(f"{S}_PHIX", m.PhiX) + _arr(f"{S}_HXV", m.hx)
    out += _arr(f"{S}_HXM", m.Hx) + _arr(f"{S}_PHIF", m.PhiF) + _arr(f"{S}_HF", m.hf)
    out += _arr(f"{S}_SLOPE", m.ss_map[:, 0]) + _arr(f"{S}_BASE", m.ss_map[:, 1])
    out += _arr(f"{S}_TA", a) + _arr(f"{S}_TC0", c0) + _arr(f"{S}_TB", b)
    out += _arr(f"{S}_LAMROWS", m.lam_rows)
    out += f"static const double {S}_LO = {m.lo:.17g}, {S}_HI = {m.hi:.17g}, " \
           f"{S}_SCALE = {m.scale:.17g};\n"
    return out, dims


def _sub_fn(p: str, P: str, s: str) -> str:
    S = f"{P}_{s.upper()}"
    return f"""
int {p}_{s}_qp(const double *x, double r, double d, double *g, double *lbx, double *ubx,
              double *uba, double *xs, double *us, double *lam, int *reachable) {{
    double z[{S}_NS + 1], dx[{S}_NS], hxs[{S}_NH + 1], r_lo = -INFINITY, r_hi = INFINITY;
    double l = INFINITY, sh, v;
    int i, k, j, feasible = 1;
    for (i = 0; i < {S}_NT; i++) {{                 /* a r <= c0 - b d, each row */
        double a = {S}_TA[i], c = {S}_TC0[i] - {S}_TB[i] * d;
        if (a > 1e-12) {{ if (c / a < r_hi) r_hi = c / a; }}
        else if (a < -1e-12) {{ if (c / a > r_lo) r_lo = c / a; }}
        else if (c < -1e-12) feasible = 0;
    }}
    *reachable = feasible && r_lo <= r && r <= r_hi;
    if (r_lo <= r_hi) r = r < r_lo ? r_lo : (r > r_hi ? r_hi : r);
    for (i = 0; i <= {S}_NS; i++) z[i] = {S}_BASE[i] * d + {S}_SLOPE[i] * r;
    for (i = 0; i < {S}_NS; i++) xs[i] = z[i];
    *us = z[{S}_NS];
    if (!feasible || r_lo > r_hi) *us = *us < {S}_LO ? {S}_LO : (*us > {S}_HI ? {S}_HI : *us);
    for (i = 0; i < {S}_NH; i++) {{                 /* H_x x_s */
        hxs[i] = 0;
        for (j = 0; j < {S}_NS; j++) hxs[i] += {S}_HXM[i * {S}_NS + j] * xs[j];
    }}
    for (i = 0; i < {S}_NH + 2; i++) {{              /* lam = min (c_i - shift_i) / c_i */
        sh = i < {S}_NH ? hxs[i] : (i == {S}_NH ? *us : -*us);
        v = ({S}_LAMROWS[i] - sh) / {S}_LAMROWS[i];
        if (v < l) l = v;
    }}
    *lam = l < 0 ? 0 : (l > 1 ? 1 : l);
    for (j = 0; j < {S}_NS; j++) dx[j] = x[j] - xs[j];
    for (k = 0; k < {S}_NQ; k++) {{
        g[k] = 0;
        for (j = 0; j < {S}_NS; j++) g[k] += {S}_G2[k * {S}_NS + j] * dx[j];
        lbx[k] = ({S}_LO - *us) / {S}_SCALE;
        ubx[k] = ({S}_HI - *us) / {S}_SCALE;
    }}
    for (i = 0; i < {S}_NRX; i++) {{                 /* state rows k = 1..N-1 */
        j = {S}_NH ? i % ({S}_NH ? {S}_NH : 1) : 0;
        v = {S}_HXV[j] - hxs[j];
        for (sh = 0, j = 0; j < {S}_NS; j++) sh += {S}_PHIX[i * {S}_NS + j] * dx[j];
        uba[i] = v - sh;                            /* (h_x - H_x x_s) - Phi_x dx0 */
    }}
    for (i = 0; i < {S}_NF; i++) {{                  /* terminal rows */
        v = *lam * {S}_HF[i];
        for (sh = 0, j = 0; j < {S}_NS; j++) sh += {S}_PHIF[i * {S}_NS + j] * dx[j];
        uba[{S}_NRX + i] = v - sh;                  /* lam h_f - Phi_f dx0 */
    }}
    return 0;
}}
"""




def _sub_solver(p: str, P: str, s: str, heading: bool) -> str:
    """The C mirror of DaqpQP (setup, solve) and SubsystemMPC.solve for subsystem s."""
    S = f"{P}_{s.upper()}"
    q = f"{p}_{s}"
    return f"""
static int {q}_setup({q}_daqp *q) {{                   /* DaqpQP.__init__ (in init) */
    int i, flag;
    allocate_daqp_settings(&q->work);                    /* DAQP's default settings */
    for (i = 0; i < {S}_NQ; i++) q->f[i] = 0;
    for (i = 0; i < {S}_NQ + {S}_NC; i++) {{
        q->bu[i] = DAQP_INF;
        q->bl[i] = -DAQP_INF;
        q->sense[i] = 0;
    }}
    q->qp.n = {S}_NQ; q->qp.m = {S}_NQ + {S}_NC; q->qp.ms = {S}_NQ;
    q->qp.H = {S}_H; q->qp.f = q->f; q->qp.A = {S}_NC ? {S}_A : NULL;
    q->qp.bupper = q->bu; q->qp.blower = q->bl; q->qp.sense = q->sense;
    q->qp.break_points = NULL; q->qp.nh = 0; q->qp.problem_type = 0;
    flag = setup_daqp_main(&q->qp, &q->work, NULL, 0);
    q->has_model = flag >= 0;
    return flag < 0 ? flag : 0;
}}

/* DaqpQP._setup after a failed solve: the workspace as a fresh setup_daqp_main leaves it
   (allocate_daqp_workspace's and setup_daqp_ldp's initial values, then the same LDP update),
   formed in place: no heap call */
static int {q}_reset({q}_daqp *q, const double *g) {{
    DAQPWorkspace *w = &q->work;
    int i;
    for (i = 0; i < {S}_NQ; i++) q->f[i] = g[i];
    for (i = 0; i < {S}_NQ + {S}_NC; i++) {{
        q->bu[i] = DAQP_INF;
        q->bl[i] = -DAQP_INF;
        q->sense[i] = 0;
    }}
    daqp_default_settings(w->settings);
    for (i = 0; i < {S}_NQ; i++) {{
        w->u[i] = 0;
        w->prox_mask[i] = 0;
        w->scaling[i] = 1;
    }}
    w->x = w->u;
    w->n_prox = 0;
    w->state = 0;
    w->soft_slack = 0;
    w->outer_iter = 1;
    reset_daqp_workspace(w);
    return daqp_update_ldp(DAQP_UPDATE_M | DAQP_UPDATE_d | DAQP_UPDATE_sense | DAQP_UPDATE_Rinv |
                           DAQP_UPDATE_v, w, &q->qp) < 0;
}}

static double {q}_bound(double v) {{                 /* |v| >= 1e20: DAQP's infinity */
    return fabs(v) >= {P}_INF ? (v > 0 ? DAQP_INF : -DAQP_INF) : v;
}}

/* DaqpQP.solve: returns 1 if DAQP found the optimum (exit flag > 0) */
static int {q}_solve({q}_daqp *q, const double *g, const double *lbx, const double *ubx,
                     const double *uba, int warm, double *U, int *iters) {{
    DAQPResult res;
    int i, mask = DAQP_UPDATE_v | DAQP_UPDATE_d;
    for (i = 0; i < {S}_NQ; i++) {{
        q->bl[i] = {q}_bound(lbx[i]);
        q->bu[i] = {q}_bound(ubx[i]);
        q->f[i] = g[i];
    }}
    for (i = 0; i < {S}_NC; i++) {{
        q->bl[{S}_NQ + i] = -DAQP_INF;
        q->bu[{S}_NQ + i] = {q}_bound(uba[i]);
    }}
    if (!warm || q->cold) {{                            /* no working set to start from */
        q->cold = 0;
        for (i = 0; i < {S}_NQ + {S}_NC; i++) q->sense[i] = 0;
        mask |= DAQP_UPDATE_sense;
    }}
    daqp_update_ldp(mask, &q->work, &q->qp);
    memset(&res, 0, sizeof res);
    res.x = U;
    res.lam = q->lam;
    daqp_solve(&res, &q->work);
    *iters = res.iter;
    if (res.exitflag > 0) return 1;
    if ({q}_reset(q, g)) q->broken = 1;   /* a failed solve's working set is no start */
    return 0;
}}

/* SubsystemMPC.solve: the subsystem input (deviation from hover), status OK (solved),
   RELAXED (terminal rows dropped), FALLBACK (failed: the saturated LQR law) */
static int {q}_step({q}_daqp *q, const double *x, double r, double d, double *u, int *status,
                    int *iters) {{
    double g[{S}_NQ], lbx[{S}_NQ], ubx[{S}_NQ], uba[{S}_NC + 1], xs[{S}_NS], us, lam;
    double U[{S}_NQ], du, v;
    int i, reach, ok;
    {q}_qp(x, r, d, g, lbx, ubx, uba, xs, &us, &lam, &reach);
    ok = {q}_solve(q, g, lbx, ubx, uba, 1, U, iters);
    *status = {P}_OK;
    if (!ok) {{                                          /* drop the terminal rows */
        for (i = {S}_NRX; i < {S}_NC; i++) uba[i] = {P}_INF;
        ok = {q}_solve(q, g, lbx, ubx, uba, 0, U, iters);
        *status = ok ? {P}_RELAXED : {P}_FALLBACK;
        q->cold = 1;                     /* its working set is no start for the full QP */
    }}
    if (ok) du = U[0] * {S}_SCALE;
    else {{                                              /* the saturated LQR law */
        for (v = 0, i = 0; i < {S}_NS; i++) v += {S}_K[i] * (x[i] - xs[i]);
        du = v < {S}_LO - us ? {S}_LO - us : (v > {S}_HI - us ? {S}_HI - us : v);
        q->cold = 1;
    }}
    v = us + du;
    *u = v < {S}_LO ? {S}_LO : (v > {S}_HI ? {S}_HI : v);
    return q->broken ? {P}_ERROR : 0;
}}
"""


def _step_source(p: str, P: str, heading: bool) -> str:
    setup = "".join(f"    s->{n}.cold = 1;\n"
                    f"    if ({p}_{n}_setup(&s->{n})) return {P}_ERROR;\n" for n in SUBS)
    free_ = "".join(f"    if (s->{n}.has_model) {{ free_daqp_workspace(&s->{n}.work); "
                    f"free_daqp_ldp(&s->{n}.work); }}\n"
                    f"    else if (s->{n}.work.settings) free(s->{n}.work.settings);\n"
                    for n in SUBS)
    idx = {n: rb.SUBSYSTEMS[n][0] for n in SUBS}
    states = "".join(f"    double x_{n}[{len(idx[n])}] = {{"
                     + ", ".join(f"xh[{i}]" for i in idx[n]) + "};\n" for n in SUBS)
    rot = ("    c = cos(x[5]); sn = sin(x[5]);                 /* Rz(-yaw): heading frame */\n"
           "    xh[6] = c * x[6] + sn * x[7]; xh[7] = -sn * x[6] + c * x[7];\n"
           "    xh[9] = c * x[9] + sn * x[10]; xh[10] = -sn * x[9] + c * x[10];\n"
           "    px = c * ref[0] + sn * ref[1]; py = -sn * ref[0] + c * ref[1];\n") if heading \
        else "    px = ref[0]; py = ref[1];\n"
    solves = "".join(
        f"    err |= {p}_{n}_step(&s->{n}, x_{n}, r_{n}, 0.0, &info->dv[{rb.SUBSYSTEMS[n][1]}], "
        f"&info->status[{k}], &info->iterations[{k}]);\n" for k, n in enumerate(SUBS))
    return f"""
int {p}_init({p}_state *s) {{
    memset(s, 0, sizeof *s);
{setup}    return {P}_OK;
}}

void {p}_free({p}_state *s) {{
{free_}    memset(s, 0, sizeof *s);
}}

void {p}_merge(const double dv[4], double u[4]) {{
    int i, j;
    for (i = 0; i < 4; i++) {{
        double v = 0;
        for (j = 0; j < 4; j++) v += {P}_TINV[4 * i + j] * dv[j];
        v = {p}_u_hover[i] + v;                                 /* u_s + T^-1 dv */
        u[i] = v < {P}_U_MIN ? {P}_U_MIN : (v > {P}_U_MAX ? {P}_U_MAX : v);
    }}
}}

int {p}_step({p}_state *s, const double x[{P}_NX], const double ref[{P}_REF_LEN],
             double u[{P}_NU], {p}_info *info) {{
    double xh[{P}_NX], c, sn, px, py;
    {p}_info local;
    int i, err = 0, worst = {P}_OK;
    if (!info) info = &local;
    for (i = 0; i < {P}_NX; i++) xh[i] = x[i];
{rot}{states}    double r_x = px, r_y = py, r_z = ref[2];
    double r_yaw = x[5] + atan2(sin(ref[3] - x[5]), cos(ref[3] - x[5]));   /* nearest yaw copy */
{solves}    {p}_merge(info->dv, u);
    for (i = 0; i < 4; i++) if (info->status[i] > worst) worst = info->status[i];
    return err ? {P}_ERROR : worst;
}}
"""


def layout(p: str) -> Layout:
    """The harness's and the example's view of a linear MPC step."""
    P = p.upper()
    return Layout(
        prefix=p, inputs=16, n_real=8, n_exact=4, n_info=4,
        call=f"""    {p}_info info;
    int i;
    st = {p}_step(&s, in, in + {P}_NX, out, &info);
    for (i = 0; i < 4; i++) {{
        out[4 + i] = info.dv[i];
        out[8 + i] = info.status[i];
        out[12 + i] = info.iterations[i];
    }}""",
        example="""        // the state held at hover at the origin, level (x = 0)
        ref[0] = 1.0;                            // 1 m ahead, 1 m up, yaw 0
        ref[2] = 1.0;""",
        example_call=f"        st = {p}_step(&state_, x, ref, u, nullptr);",
        columns=("u_1", "u_2", "u_3", "u_4", "dv_F", "dv_M_alpha", "dv_M_beta", "dv_M_gamma",
                 "status_x", "status_y", "status_z", "status_yaw", "iterations_x",
                 "iterations_y", "iterations_z", "iterations_yaw"))


def export_linear_mpc(art: dict, ctrl, folder: Path) -> dict:
    p = c_prefix(art["name"])
    P = p.upper()
    data, dims, types = "", {}, ""
    for s in SUBS:
        m = ctrl.mpcs[s]
        if m.qp.plugin != "daqp":
            raise RecipeError(f"controller {art['name']}: solver {m.qp.plugin!r} has no C "
                              "sources here; the C export solves its QPs with DAQP "
                              "(solver: daqp)")
        d, dims[s] = _sub_data(P, s, m)
        data += d
        types += (f"typedef struct {{\n    DAQPWorkspace work;\n    DAQPProblem qp;\n"
                  f"    double f[{m.N}], bu[{m.N + m.n_con}], bl[{m.N + m.n_con}], "
                  f"lam[{m.N + m.n_con}];\n    int sense[{m.N + m.n_con}], cold, has_model, "
                  f"broken;\n}} {p}_{s}_daqp;\n")
    header = _header(p, art, ctrl, dims, types)
    (folder / f"{p}.h").write_text(prefix_daqp(header, p, "daqp/"))
    u_h = ", ".join(f"{v:.17g}" for v in ctrl.u_hover)
    tinv = ", ".join(f"{v:.17g}" for v in ctrl.Tinv.ravel())
    src = ("#include <math.h>\n#include <stdlib.h>\n#include <string.h>\n"
           '#include "api.h"\n#include "utils.h"\n' f'#include "{p}.h"\n\n'
           f"#define {P}_INF 1e20          /* the callers' no-bound (qp_solvers.INF) */\n"
           f"const double {p}_u_hover[4] = {{{u_h}}};\n"
           f"static const double {P}_TINV[16] = {{{tinv}}};\n\n"
           + data + "".join(_sub_fn(p, P, s) + _sub_solver(p, P, s, ctrl.heading)
                            for s in SUBS)
           + _step_source(p, P, ctrl.heading))
    (folder / f"{p}.c").write_text(prefix_daqp(src, p, "daqp/"))
    daqp = copy_daqp(folder, p)
    lay = layout(p)
    inputs, outputs, start = record(ctrl)
    steps = write_test_data(folder, inputs, outputs)
    emit(folder, lay, [f"{p}.h", f"{p}.c"], daqp["sources"],
         title=f"linear_mpc controller '{art['name']}'",
         recorded=f"{steps} steps of {ctrl.period:g} s of the controller flying the rigid-body "
                  f"model of its airframe from {start} m, yaw 45 deg, to the origin, then to a "
                  "step of the reference at 4 s: relaxed solves (failed full QPs) included")
    return {"prefix": p, "nx": 12, "nu": 4, "n": max(d["N"] for d in dims.values()),
            "n_ref": 1, "ref_len": 4, "period_s": float(ctrl.period), "subsystems": dims,
            "u_unit": f"per-motor input unit: thrust k_F u [N], k_F = {ctrl.airframe.k_F:g}",
            "qp_solver": {"name": "daqp", **daqp}, "test_steps": steps}


def _header(p, art, ctrl, dims, types) -> str:
    P = p.upper()
    decl = "".join(f"int {p}_{s}_qp(const double *x, double r, double d, double *g, double *lbx, "
                   f"double *ubx,\n              double *uba, double *xs, double *us, "
                   f"double *lam, int *reachable);\n" for s in SUBS)
    rows = []
    for s in SUBS:
        idx, j = rb.SUBSYSTEMS[s][0], rb.SUBSYSTEMS[s][1]
        rows.append(f" *   {s:4s} state = plant state indices {list(idx)}, n = {dims[s]['n']}, "
                    f"horizon N = {dims[s]['N']}, {dims[s]['nc']} rows; input dv[{j}]")
    frame = "heading frame (velocity and position rotated by Rz(-yaw))" if ctrl.heading \
        else "world frame"
    af = ctrl.airframe
    lo_n, hi_n = af.k_F * af.u_min, af.k_F * af.u_max
    n_max = max(d["N"] for d in dims.values())
    return f"""/* {p}: the step of quadsyn controller '{art['name']}' (linear_mpc: four
 * decoupled subsystem MPCs on the rigid-body model of airframe '{af.name}',
 * Ts = {ctrl.period:g} s), exported C with DAQP {DAQP_VERSION}. Call {p}_step every
 * {P}_PERIOD_S seconds, {p}_init once before (it allocates DAQP's workspaces; {p}_free then
 * {p}_init to reset), {p}_free after.
 *
 * int {p}_step(s, x, ref, u, info): inputs (SI units, radians)
 *   x[{P}_NX]   the plant state: body rates w_alpha, w_beta, w_gamma [rad/s]; Euler angles
 *               alpha, beta, gamma (yaw) [rad]; velocity v_x, v_y, v_z [m/s] and position
 *               x, y, z [m], world frame;
 *   ref[{P}_REF_LEN] the reference now: position x, y, z [m] and yaw [rad], world frame.
 *   (No input history: the linear MPC takes no previous command.)
 * Outputs:
 *   u[{P}_NU]   the four motor commands in the airframe's input unit, per motor: thrust
 *               {P}_K_F * u [N] ({P}_K_F = {af.k_F:g} N per unit), yaw reaction moment
 *               {P}_K_M * u [N m]; u = clip(u_s + T^-1 dv, {P}_U_MIN, {P}_U_MAX) (the
 *               range [{af.u_min:g}, {af.u_max:g}] units = [{lo_n:g}, {hi_n:g}] N per motor), u_s =
 *               {p}_u_hover (hover);
 *   info (may be NULL):
 *     dv[4]         the virtual inputs (F [N], M_alpha, M_beta, M_gamma [N m]) as deviations
 *                   from hover;
 *     status[4]     per subsystem x, y, z, yaw: {P}_OK (solved), {P}_RELAXED (the QP without
 *                   the terminal rows), {P}_FALLBACK (failed: the saturated LQR law);
 *     iterations[4] DAQP's iterations per subsystem (of the last QP solved).
 * Returns the worst subsystem status, or {P}_ERROR if DAQP refused a QP's constant matrices.
 * Subsystems (states in the {frame}):
{chr(10).join(rows)}
 * Per subsystem and step, {p}_<s>_qp fills min 1/2 U' H U + g' U s.t. lbx <= U <= ubx,
 * A U <= uba (H, A: {P}_<S>_H, _A, row-major; the first _NRX rows of A are state
 * constraints, the last _NF the terminal set), solved by DAQP with dv_s = us + U[0] _SCALE.
 * Memory: DAQP's workspaces are allocated by {p}_init (and freed by {p}_free); a step makes
 * no heap call, also after a failed solve (the workspace is set up again in place).
 */
#ifndef {P}_H
#define {P}_H

#include "api.h"

#ifdef __cplusplus
extern "C" {{
#endif

#define {P}_NX 12                 /* plant state */
#define {P}_NU 4                  /* motor commands */
#define {P}_N {n_max}                  /* horizon [periods], the longest subsystem's */
#define {P}_N_REF 1               /* reference samples: the pose now */
#define {P}_REF_LEN 4
#define {P}_PERIOD_S {float(ctrl.period):.17g}
#define {P}_U_MIN {float(af.u_min):.17g}          /* [input unit] */
#define {P}_U_MAX {float(af.u_max):.17g}          /* [input unit] */
#define {P}_K_F {float(af.k_F):.17g}              /* thrust per input unit [N] */
#define {P}_K_M {float(af.k_M):.17g}              /* yaw moment per input unit [N m] */
#define {P}_OK 0                  /* status codes */
#define {P}_RELAXED 1
#define {P}_FALLBACK 2
#define {P}_ERROR (-1)

extern const double {p}_u_hover[4];       /* the hover command u_s [input unit] */

{types}
typedef struct {{ {' '.join(f'{p}_{s}_daqp {s};' for s in SUBS)} }} {p}_state;

typedef struct {{
    double dv[4];
    int status[4], iterations[4];
}} {p}_info;

int {p}_init({p}_state *s);
void {p}_free({p}_state *s);
int {p}_step({p}_state *s, const double x[{P}_NX], const double ref[{P}_REF_LEN],
             double u[{P}_NU], {p}_info *info);
{decl}void {p}_merge(const double dv[4], double u[4]);

#ifdef __cplusplus
}}
#endif

#endif
"""


STATUS = {"solved": 0, "relaxed": 1, "failed": 2}


def step_inputs(ctrl, t, x, ref) -> np.ndarray:
    """The plant state and the reference now, as the Python step reads them."""
    p, _, _ = ref.eval(t)
    return np.concatenate([np.asarray(x, float), np.asarray(p, float).ravel()[:4]])


def step_outputs(ctrl, u) -> np.ndarray:
    """The harness's output line of the Python step just taken (u, dv, statuses, iterations)."""
    d = ctrl.diagnostics
    return np.concatenate([np.asarray(u, float), ctrl.last_dv,
                           [STATUS[d[f"{s}_status"]] for s in SUBS],
                           [d[f"{s}_iterations"] for s in SUBS]])


RECORD_START = [9.0, -7.0, 5.0]      # far: the terminal set is out of reach at first (relaxed)


def record(ctrl) -> tuple[np.ndarray, np.ndarray, list]:
    """The export's test data: the steps of a closed-loop run of the Python controller on its
    airframe's rigid-body model (and where it started)."""
    from ..sim.closed_loop import simulate
    from ..sim.plants import initial_state
    from ..sim.references import Steps
    from .record import Recorder
    rec = Recorder(ctrl, step_inputs, step_outputs)
    x0 = initial_state("rigid_body", {"position": RECORD_START, "yaw_deg": 45}, "initial")
    simulate(rb.RigidBodyPlant(ctrl.airframe), rec,
             Steps([0.0, 4.0], [[0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 0.5, 1.0]]), x0, 8.0, 0.01)
    ctrl.reset()
    return np.array(rec.rows_in), np.array(rec.rows_out), RECORD_START
