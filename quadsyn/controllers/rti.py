"""Real-time iteration for the multiple-shooting NMPC: one Gauss-Newton SQP step per control step.

The NMPC's cost is quadratic in the decision vector w = (X_0..X_N, U_0..U_{N-1}), so its Hessian
H is constant and the Gauss-Newton Hessian of the Lagrangian is H (the dynamics' curvature is
dropped, as in acados' RTI). At the shifted previous solution the multiple-shooting QP

    min 1/2 dw' H dw + grad_f' dw   s.t.  dX_0 = -gap_0,
                                          dX_{k+1} = A_k dX_k + B_k dU - gap_{k+1},
                                          rate limits and the Lyapunov half-space on dU,
                                          input bounds on U + dU

is condensed: dX_k = E_k dU + e_k with E_{k+1} = A_k E_k + B_k, e_{k+1} = A_k e_k - gap_{k+1}, which
leaves a dense QP in dU alone (4N variables), solved by DAQP (dual active set) through its own
API and warm-started from its previous working set. The linearization (gaps, their Jacobian, the
cost gradient) is expanded to scalar operations; it and the condensing are generated as C and
compiled once, cached by a hash of the problem (:mod:`quadsyn.controllers.solver_cache`), and
write into fixed buffers. Two compiled forms: :func:`condense` gives H_c, g_c, E and e;
:func:`condense_gradient` gives g_c and e by an adjoint sweep and E dU by a forward one, without
forming E or H_c (the dearest products), for the steps that keep H_c (``hessian_refresh``).
The rate-limit matrix and the QP solver are built in the constructor, so a step converts no
constant data.
"""

from __future__ import annotations

import casadi as ca
import daqp
import numpy as np

from .solver_cache import bind, compiled

INF = 1e20              # the callers' "no bound"
DAQP_INF = 1e30         # DAQP's infinity


def _cost_hessian(nlp: dict, nX: int):
    """(h_X, H_U): the cost's constant Hessian, diagonal on the states, no cross terms."""
    w, p, f = nlp["x"], nlp["p"], nlp["f"]
    H = ca.hessian(f, w)[0]
    if ca.depends_on(H, ca.vertcat(w, p)):
        raise ValueError("RTI needs a cost quadratic in the decision variables")
    Hd = ca.Function("H", [w, p], [ca.densify(H)])(np.zeros(w.shape[0]),
                                                     np.zeros(p.shape[0])).full()
    HX = Hd[:nX, :nX]
    if np.any(Hd[:nX, nX:]) or np.any(HX - np.diag(np.diag(HX))):
        raise ValueError("RTI condensing assumes a diagonal state cost and no cross terms")
    return np.diag(HX).copy(), Hd[nX:, nX:]


def _linearization(nlp: dict, layout: dict, name: str):
    """(gaps, their Jacobian, the cost gradient) at (w, p), expanded to scalar operations:
    straight-line C, about ten times faster than the Jacobian of the MX graph."""
    w, p, f, g = nlp["x"], nlp["p"], nlp["f"], nlp["g"]
    gaps = g[: layout["n_gap"]]
    lin = ca.Function(f"{name}_lin", [w, p], [gaps, ca.jacobian(gaps, w),
                                             ca.gradient(f, w)]).expand()
    return lin(w, p)


def _blocks(Jg, nx: int, nX: int, k: int):
    """(A_k, B_k) of X_{k+1} = A_k X_k + B_k U from the gaps' Jacobian (gap = X_{k+1} - Phi)."""
    rows = slice(nx * (k + 1), nx * (k + 2))
    return -Jg[rows, nx * k: nx * (k + 1)], -Jg[rows, nX:]


def condense(nlp: dict, layout: dict, name: str = "cond") -> ca.Function:
    """The condensing function (w, p) -> (H_c, g_c, E, e) of the NLP's Gauss-Newton QP.

    H_c = E' H_X E + H_U and g_c = E' (grad_X + H_X e) + grad_U, with E, e stacked over the nodes.
    """
    w, p = nlp["x"], nlp["p"]
    nx, N = layout["nx"], layout["N"]
    nX = nx * (N + 1)
    hx, HU = _cost_hessian(nlp, nX)
    gaps, Jg, grad = _linearization(nlp, layout, name)
    nU = w.shape[0] - nX
    E = [ca.MX(nx, nU)]                                   # E_0 = 0
    e = [-gaps[:nx]]                                      # e_0 = -gap_0
    for k in range(N):
        A_k, B_k = _blocks(Jg, nx, nX, k)
        E.append(ca.mtimes(A_k, E[-1]) + B_k)             # E_{k+1} = A_k E_k + B_k
        e.append(ca.mtimes(A_k, e[-1]) - gaps[nx * (k + 1): nx * (k + 2)])   # e_{k+1}
    Ef, ef = ca.vertcat(*E), ca.vertcat(*e)
    keep = np.flatnonzero(hx > 0).tolist()                # only weighted states enter H_c
    Ew = Ef[keep, :]
    Hc = ca.mtimes(Ew.T, ca.diag(ca.DM(hx[keep])) @ Ew) + ca.DM(HU)   # E' H_X E + H_U
    gc = ca.mtimes(Ef.T, grad[:nX] + ca.DM(hx) * ef) + grad[nX:]     # E'(grad_X + H_X e) + grad_U
    return ca.Function(name, [w, p], [ca.densify(Hc), ca.densify(gc), ca.densify(Ef),
                                       ca.densify(ef)])


def condense_gradient(nlp: dict, layout: dict, name: str = "condg"):
    """The condensed gradient without E: (w, p) -> (g_c, e, J) and the prediction (J, dU) -> E dU.

    g_c = E' q + grad_U with q_k = grad_{X_k} + h_{X_k} e_k is summed backwards (an adjoint):
    lam_N = q_N, lam_k = q_k + A_k' lam_{k+1}, g_c = grad_U + sum_k B_k' lam_{k+1}; E dU runs
    forwards, d_0 = 0, d_{k+1} = A_k d_k + B_k dU, from the Jacobian nonzeros J of the first.
    """
    w, p = nlp["x"], nlp["p"]
    nx, N = layout["nx"], layout["N"]
    nX = nx * (N + 1)
    hx, _ = _cost_hessian(nlp, nX)
    gaps, Jg, grad = _linearization(nlp, layout, name)
    e = [-gaps[:nx]]                                      # e_0 = -gap_0
    for k in range(N):
        A_k, _ = _blocks(Jg, nx, nX, k)
        e.append(ca.mtimes(A_k, e[-1]) - gaps[nx * (k + 1): nx * (k + 2)])   # e_{k+1}
    q = [grad[nx * k: nx * (k + 1)] + ca.DM(hx[nx * k: nx * (k + 1)]) * e[k]
         for k in range(N + 1)]
    lam, gc = q[N], grad[nX:]
    for k in range(N - 1, -1, -1):
        A_k, B_k = _blocks(Jg, nx, nX, k)
        gc = gc + ca.mtimes(B_k.T, lam)                   # B_k' lam_{k+1}
        lam = q[k] + ca.mtimes(A_k.T, lam)                # lam_k = q_k + A_k' lam_{k+1}
    grad_fn = ca.Function(name, [w, p], [ca.densify(gc), ca.densify(ca.vertcat(*e)),
                                         Jg.nonzeros() and ca.vertcat(*Jg.nonzeros())])
    J = ca.MX.sym("J", Jg.sparsity())
    dU = ca.MX.sym("dU", w.shape[0] - nX)
    d = [ca.MX.zeros(nx)]
    for k in range(N):
        A_k, B_k = _blocks(J, nx, nX, k)
        d.append(ca.mtimes(A_k, d[-1]) + ca.mtimes(B_k, dU))   # d_{k+1} = A_k d_k + B_k dU
    return grad_fn, ca.Function(f"{name}_pred", [J, dU], [ca.densify(ca.vertcat(*d))])


class CondensedRti:
    """One condensed Gauss-Newton step of the NMPC's NLP per call.

    The dense QP in dU is solved by DAQP through its own API (``daqp.Model``): its matrices are
    factored by ``setup``/``update(H, A)``, and a step that changes only the gradient and the
    bounds re-uses that factorization and starts from the previous working set. The rate rows
    are constant; the summed Lyapunov row (``lyapunov_row``) and bounded states change with
    every step. ``hessian_refresh = n`` condenses H_c afresh every n-th step (1: every step, the
    plain Gauss-Newton RTI) and keeps it in between, when the rows are constant: the gradient,
    the prediction E, e and the bounds stay exact at every step, so the iteration has the NLP's
    KKT points as its fixed points (a fixed-Hessian iteration of multi-level RTI, Bock et al.
    2007); a cold start and every warm-up iteration condense H_c afresh.

    Parameters
    ----------
    nlp : dict
        {x, p, f, g} of :func:`quadsyn.controllers.nmpc_ocp.build_ocp` (g: gaps, rates, Lyapunov),
        built with MX symbols.
    layout : dict
        Its sizes.
    key : dict
        Identifies the problem for the compiled-code cache.
    state_rows : sequence of int
        Indices into w of bounded states; they become rows of the condensed QP.
    lyapunov_row : bool
        Whether the QP has the summed Lyapunov row lyap_a' U_0 <= ubg[-1].
    rate_rows : bool
        Whether the QP has the rate rows (False: no rate limit).
    hessian_refresh : int
        Steps between two condensings of H_c (see above).
    """

    def __init__(self, nlp: dict, layout: dict, key: dict, name: str = "nmpc",
                 state_rows=(), lyapunov_row: bool = True, rate_rows: bool = True,
                 hessian_refresh: int = 1):
        w, p, g = nlp["x"], nlp["p"], nlp["g"]
        nx, nu, N = layout["nx"], layout["nu"], layout["N"]
        self.nx, self.nu, self.N = nx, nu, N
        self.nX = nX = nx * (N + 1)
        self.nU = nU = nu * N
        self.refresh = max(1, int(hessian_refresh))
        full = compiled(condense(nlp, layout, f"{name}_cond"), {**key, "function": "condense"})
        grad, pred = condense_gradient(nlp, layout, f"{name}_condg")
        grad = compiled(grad, {**key, "function": "condense_gradient"})
        pred = compiled(pred, {**key, "function": "prediction"})
        # the QP's rows on dU: rates (constant), the summed Lyapunov row, bounded states
        ng, nrate = layout["n_gap"], layout["n_rate"] if rate_rows else 0
        rows = [g[ng:ng + nrate]] + ([g[-1]] if lyapunov_row else [])
        Jr = ca.Function("Jr", [w, p], [ca.densify(ca.jacobian(ca.vertcat(*rows), w)[:, nX:])])
        self._ngap, self._nrate, self._lyap = ng, nrate, bool(lyapunov_row)
        self._nr = nrate + int(self._lyap)
        self._srows = np.asarray(state_rows, int)
        self._nA = self._nr + self._srows.shape[0]
        self.varying = self._lyap or self._srows.size > 0
        self._A = np.zeros((self._nA, nU))
        self._A[: self._nr] = Jr(np.zeros(w.shape[0]), np.zeros(p.shape[0])).full()
        # compiled condensing on buffers (dense, column-major: H_c symmetric, E as (nU, nX))
        self._w, self._p = np.zeros(w.shape[0]), np.zeros(p.shape[0])
        self._H, self._g = np.zeros((nU, nU)), np.zeros(nU)
        self._E, self._e = np.zeros(nX * nU), np.zeros(nX)
        self._full = bind(full, [self._w, self._p], [self._H, self._g, self._E, self._e])
        self._J, self._dU, self._d = np.zeros(grad.nnz_out(2)), np.zeros(nU), np.zeros(nX)
        self._grad = bind(grad, [self._w, self._p], [self._g, self._e, self._J])
        self._pred = bind(pred, [self._J, self._dU], [self._d])
        self._Et = self._E.reshape(nU, nX)                   # E', row-major: dU @ E' = E dU
        self._Ef = self._Et.T                                # a view: E as (nX, nU)
        self._bl, self._bu = np.zeros(nU + self._nA), np.zeros(nU + self._nA)
        self._rate = np.zeros(nrate)
        self._sense = np.zeros(nU + self._nA, dtype=np.intc)
        self._model = daqp.Model()
        self._model.settings = {"primal_tol": 1e-9}  # DAQP's default 1e-6 is the step's own check
        self._outs = (np.zeros(w.shape[0]), np.zeros(w.shape[0]))
        self._k = 0                                          # steps made (alternates _outs)
        self.reset()

    def reset(self) -> None:
        """Forget the working set and the Hessian: the next step starts cold."""
        self._cold, self._age = True, self.refresh

    def step(self, w, p, lbx, ubx, lbg, ubg, lyap_a=None, u_prev=None):
        """(w + dw, success) for one Gauss-Newton step from ``w``.

        The rate rows of g are U_0 - u_prev and U_k - U_{k-1}; the last row is lyap_a' U_0.
        ``lbx``, ``ubx``, ``lbg``, ``ubg`` are the NLP's bounds (full layout). The returned
        vector is one of two buffers used in turn: it stays valid until the step after next.
        """
        nX, nU, nu, nrate, sr = self.nX, self.nU, self.nu, self._nrate, self._srows
        self._w[:] = w
        self._p[:] = p
        full = self._cold or self.varying or self._age >= self.refresh
        if (self._full if full else self._grad)():
            return w, False
        U = w[nX:]
        bl, bu, A = self._bl, self._bu, self._A
        np.subtract(lbx[nX:], U, out=bl[:nU])
        np.subtract(ubx[nX:], U, out=bu[:nU])
        if nrate:                                            # U_0 - u_prev, U_k - U_{k-1}
            r = self._rate
            np.subtract(U[nu:], U[:-nu], out=r[nu:])
            np.subtract(U[:nu], u_prev, out=r[:nu])
            ng = self._ngap
            np.subtract(lbg[ng:ng + nrate], r, out=bl[nU:nU + nrate])
            np.subtract(ubg[ng:ng + nrate], r, out=bu[nU:nU + nrate])
        if self._lyap:
            A[nrate, :nu] = lyap_a
            bl[nU + nrate] = -DAQP_INF
            bu[nU + nrate] = DAQP_INF if ubg[-1] >= INF else ubg[-1] - lyap_a @ U[:nu]
        if sr.size:                    # lb - X - e <= E dU <= ub - X - e
            A[self._nr:] = self._Ef[sr]
            xs = w[sr] + self._e[sr]
            np.subtract(lbx[sr], xs, out=bl[nU + self._nr:])
            np.subtract(ubx[sr], xs, out=bu[nU + self._nr:])
        model = self._model
        if self._cold:                 # a fresh factorization and an empty working set
            self._sense[:] = 0
            if model.setup(self._H, self._g, A, bu, bl, self._sense)[0] < 0:
                return w, False
        elif full:                     # new matrices, the previous working set as the start
            model.update(H=self._H, f=self._g, A=A if self._nA else None, bupper=bu, blower=bl)
        else:
            model.update(f=self._g, bupper=bu, blower=bl)
        self._cold = False
        self._age = 1 if full else self._age + 1
        dU, _, flag, _ = model.solve()
        if flag <= 0 or not np.isfinite(dU).all():
            self.reset()               # the working set of a failed solve is no start
            return w, False
        self._k += 1
        out = self._outs[self._k % 2]
        np.add(U, dU, out=out[nX:])
        if full:
            np.add(w[:nX], dU @ self._Et, out=out[:nX])
        else:
            self._dU[:] = dU
            if self._pred():
                return w, False
            np.add(w[:nX], self._d, out=out[:nX])
        out[:nX] += self._e                                  # dX = E dU + e
        return out, True
