"""C export of ``linear_mpc``: the four subsystem QPs' data and the per-step vector assembly.

Exported: every constant matrix of each subsystem's condensed QP (H, A, the maps from the state
to the linear term and the row bounds), the steady-state target (the interval of admissible
references, eq. of :meth:`SubsystemMPC.target`), the terminal-set scale, the assembly of the
step's vectors ``<p>_<sub>_qp`` and the merge of the four inputs into motor commands
``<p>_merge``. Not exported: the QP solver. DAQP's C sources are in its source distribution but
not in the installed ``daqp`` wheel, so the library holds the QP data and calls no solver; a
flight build links any dense QP solver (DAQP's ``daqp_quadprog`` takes exactly this form:
bounds first, then the rows of A). ``export.json`` says so under ``not_exported``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..controllers.motor_design import SUBS
from ..models import rigid_body as rb
from .c_files import c_prefix, harness, makefile


def _arr(name: str, v) -> str:
    v = np.atleast_1d(np.asarray(v, float)).ravel()
    body = ", ".join(f"{x:.17g}" for x in v) if v.size else "0"
    return f"static const double {name}[{max(v.size, 1)}] = {{{body}}};\n"


def _sub_data(P: str, s: str, m) -> tuple[str, dict]:
    S = f"{P}_{s.upper()}"
    a, c0, b = m._rows
    dims = {"n": m.n, "N": m.N, "nc": m.n_con, "nh": m.hx.size, "nrx": m._PhiX.shape[0],
            "nf": m.hf.size, "nt": a.size}
    macro = {"n": "NS", "N": "NQ", "nc": "NC", "nh": "NH", "nrx": "NRX", "nf": "NF", "nt": "NT"}
    out = "".join(f"#define {S}_{macro[k]} {v}\n" for k, v in dims.items())
    out += _arr(f"{S}_H", m.qp_matrices[0]) + _arr(f"{S}_A", m.qp_matrices[1])
    out += _arr(f"{S}_G2", 2 * m._G) + _arr(f"{S}_PHIX", m._PhiX) + _arr(f"{S}_HXV", m.hx)
    out += _arr(f"{S}_HXM", m.Hx) + _arr(f"{S}_PHIF", m._PhiF) + _arr(f"{S}_HF", m.hf)
    out += _arr(f"{S}_SLOPE", m.ss_map[:, 0]) + _arr(f"{S}_BASE", m.ss_map[:, 1])
    out += _arr(f"{S}_TA", a) + _arr(f"{S}_TC0", c0) + _arr(f"{S}_TB", b)
    out += _arr(f"{S}_LAMROWS", m._lam_rows)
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
        for (j = 0; j < {S}_NS; j++) v -= {S}_PHIX[i * {S}_NS + j] * dx[j];
        uba[i] = v;
    }}
    for (i = 0; i < {S}_NF; i++) {{                  /* terminal rows */
        v = *lam * {S}_HF[i];
        for (j = 0; j < {S}_NS; j++) v -= {S}_PHIF[i * {S}_NS + j] * dx[j];
        uba[{S}_NRX + i] = v;
    }}
    return 0;
}}
"""


def export_linear_mpc(art: dict, ctrl, folder: Path) -> dict:
    p = c_prefix(art["name"])
    P = p.upper()
    data, decl, dims = "", "", {}
    n_in = n_out = 0
    for s in SUBS:
        m = ctrl.mpcs[s]
        d, dims[s] = _sub_data(P, s, m)
        data += d
        decl += (f"int {p}_{s}_qp(const double *x, double r, double d, double *g, double *lbx, "
                 f"double *ubx,\n              double *uba, double *xs, double *us, "
                 f"double *lam, int *reachable);\n")
        n_in += m.n + 2
        n_out += 3 * m.N + m.n_con + m.n + 2
    header = _header(p, art, ctrl, dims, decl, n_in, n_out)
    (folder / f"{p}.h").write_text(header)
    src = "#include <math.h>\n#include <string.h>\n" + f'#include "{p}.h"\n\n' + \
        data + "".join(_sub_fn(p, P, s) for s in SUBS)
    src += _merge_and_flat(p, P, ctrl)
    (folder / f"{p}.c").write_text(src)
    (folder / "Makefile").write_text(makefile(p, [f"{p}.c"]))
    (folder / "harness.c").write_text(harness(p))
    return {"prefix": p, "n_in": n_in, "n_out": n_out, "period_s": float(ctrl.period),
            "subsystems": dims,
            "not_exported": "the QP solver: DAQP's C sources are not in the installed daqp "
                            "wheel (only in its source distribution); the library assembles "
                            "each QP and takes its solution (see the header)"}


def _header(p, art, ctrl, dims, decl, n_in, n_out) -> str:
    P = p.upper()
    rows = []
    for s in SUBS:
        idx, j = rb.SUBSYSTEMS[s][0], rb.SUBSYSTEMS[s][1]
        rows.append(f" *   {s:4s} state = plant state indices {list(idx)}, n = {dims[s]['n']}, "
                    f"horizon N = {dims[s]['N']}, {dims[s]['nc']} rows; input dv[{j}]")
    u_h = ", ".join(f"{v:.17g}" for v in ctrl.u_hover)
    tinv = ", ".join(f"{v:.17g}" for v in ctrl.Tinv.ravel())
    return f"""/* {p}: the QP data and step vectors of quadsyn controller
 * '{art['name']}' (linear_mpc,
 * four decoupled subsystem MPCs on the rigid-body model, Ts = {ctrl.period:g} s).
 * NOT INCLUDED: the QP solver (see export.json). Per subsystem s and step:
 *   {p}_<s>_qp(x_s, r, d, g, lbx, ubx, uba, xs, us, lam, reachable) fills the QP
 *     min 1/2 U' H U + g' U  s.t.  lbx <= U <= ubx,  A U <= uba       (H, A: {P}_<S>_H, _A,
 *     row-major; the first _NRX rows of A are state constraints, the last _NF the terminal set;
 *     if it is infeasible, solve again with the terminal rows' bounds at +inf (relaxed));
 *     x_s the subsystem state (indices below{', heading frame' if ctrl.heading else ''}),
 *     r its output reference (position [m] or yaw [rad]), d an input disturbance (0).
 *   Then dv_s = us + U[0] * {P}_<S>_SCALE, clipped to [{P}_<S>_LO, {P}_<S>_HI], and
 *   {p}_merge(dv, u) gives the four motor commands u = clip(u_hover + T^-1 dv, u_min, u_max)
 *   (normalised motor thrust commands, as the rigid-body plant takes them).
{chr(10).join(rows)}
 * {p}_step_flat (harness): in = per subsystem (x_s, r, d); out = per subsystem
 *   (g, lbx, ubx, uba, xs, us, lam).
 */
#ifndef {P}_H
#define {P}_H

#define {P}_PERIOD_S {float(ctrl.period):.17g}
#define {P}_N_IN {n_in}
#define {P}_N_OUT {n_out}
static const double {P}_U_HOVER[4] = {{{u_h}}};
static const double {P}_TINV[16] = {{{tinv}}};
#define {P}_U_MIN {float(ctrl.u_min):.17g}
#define {P}_U_MAX {float(ctrl.u_max):.17g}

typedef struct {{ int unused; }} {p}_state;
void {p}_init({p}_state *s);
{decl}void {p}_merge(const double dv[4], double u[4]);
int {p}_step_flat({p}_state *s, const double *in, double *out);

#endif
"""


def _merge_and_flat(p, P, ctrl) -> str:
    body = ""
    for s in SUBS:
        S = f"{P}_{s.upper()}"
        body += (f"    {{ double *g = out, *lbx = g + {S}_NQ, *ubx = lbx + {S}_NQ, "
                 f"*uba = ubx + {S}_NQ, *xs = uba + {S}_NC;\n"
                 f"      int reach;\n"
                 f"      if ({p}_{s}_qp(in, in[{S}_NS], in[{S}_NS + 1], g, lbx, ubx, uba, xs, "
                 f"xs + {S}_NS, xs + {S}_NS + 1, &reach)) return 1;\n"
                 f"      in += {S}_NS + 2; out = xs + {S}_NS + 2; }}\n")
    return f"""
void {p}_init({p}_state *s) {{ memset(s, 0, sizeof *s); }}

void {p}_merge(const double dv[4], double u[4]) {{
    int i, j;
    for (i = 0; i < 4; i++) {{
        double v = {P}_U_HOVER[i];
        for (j = 0; j < 4; j++) v += {P}_TINV[4 * i + j] * dv[j];
        u[i] = v < {P}_U_MIN ? {P}_U_MIN : (v > {P}_U_MAX ? {P}_U_MAX : v);
    }}
}}

int {p}_step_flat({p}_state *s, const double *in, double *out) {{
{body}    return 0;
}}
"""


def step_inputs(ctrl, t, x, ref) -> np.ndarray:
    """Per subsystem (state, output reference, disturbance 0) as the Python step builds them."""
    from ..controllers.linear_mpc import subsystem_references, subsystem_states
    p, _, _ = ref.eval(t)
    states = subsystem_states(np.asarray(x, float), ctrl.heading)
    refs = subsystem_references(np.asarray(x, float), p, ctrl.heading)
    return np.concatenate([np.concatenate([states[s], [refs[s], 0.0]]) for s in SUBS])


def python_outputs(ctrl, row: np.ndarray) -> np.ndarray:
    """The step_flat outputs from :meth:`SubsystemMPC.qp_vectors` (the test's reference)."""
    out, i = [], 0
    for s in SUBS:
        m = ctrl.mpcs[s]
        x, r, d = row[i:i + m.n], row[i + m.n], row[i + m.n + 1]
        i += m.n + 2
        v = m.qp_vectors(x, r, d)
        out += [v["g"], v["lbx"], v["ubx"], v["ub_x"], v["ub_f"], v["xs"], [v["us"], v["lam"]]]
    return np.concatenate(out)
