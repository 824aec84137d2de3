"""Real-time iteration for the multiple-shooting NMPC: one Gauss-Newton SQP step per control step.

The NMPC's cost is quadratic in the decision vector w = (X_0..X_N, U_0..U_{N-1}), so its Hessian
H is constant and the Gauss-Newton Hessian of the Lagrangian is H (the dynamics' curvature is
dropped, as in acados' RTI). At the shifted previous solution the multiple-shooting QP

    min 1/2 dw' H dw + grad_f' dw   s.t.  dX_0 = -gap_0,
                                          dX_{k+1} = A_k dX_k + B_k dU - gap_{k+1},
                                          rate limits and the Lyapunov half-space on dU,
                                          input bounds on U + dU

is condensed: dX_k = E_k dU + e_k with E_{k+1} = A_k E_k + B_k, e_{k+1} = A_k e_k - gap_{k+1}, which
leaves a dense QP in dU alone (4N variables), solved by DAQP (dual active set) and warm-started.
The function returning the gaps, A_k, B_k and grad_f is generated as C and compiled once, cached by
a hash of the problem (:mod:`quadsyn.controllers.solver_cache`); H, the rate-limit matrix and the
QP solver are built in the constructor.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .solver_cache import compiled


class CondensedRti:
    """One condensed Gauss-Newton step of the NMPC's NLP per call.

    Parameters
    ----------
    nlp : dict
        {x, p, f, g} of :func:`quadsyn.controllers.nmpc_ocp.build_ocp` (g: gaps, rates, Lyapunov).
    layout : dict
        Its sizes.
    key : dict
        Identifies the problem for the compiled-code cache.
    """

    def __init__(self, nlp: dict, layout: dict, key: dict, name: str = "nmpc",
                 qp_solver: str = "daqp", state_rows=()):
        w, p, f, g = nlp["x"], nlp["p"], nlp["f"], nlp["g"]
        nx, nu, N = layout["nx"], layout["nu"], layout["N"]
        self.nx, self.nu, self.N = nx, nu, N
        self.nX = nx * (N + 1)
        H = ca.hessian(f, w)[0]
        if ca.depends_on(H, ca.vertcat(w, p)):
            raise ValueError("RTI needs a cost quadratic in the decision variables")
        Hd = ca.Function("H", [w, p], [ca.densify(H)])(np.zeros(w.shape[0]),
                                                         np.zeros(p.shape[0])).full()
        HX = Hd[: self.nX, : self.nX]
        if np.any(Hd[: self.nX, self.nX:]) or np.any(HX - np.diag(np.diag(HX))):
            raise ValueError("RTI condensing assumes a diagonal state cost and no cross terms")
        self.hx, self.HU = np.diag(HX).copy(), Hd[self.nX:, self.nX:]
        gaps = g[: layout["n_gap"]]
        Jg = ca.jacobian(gaps, w)
        A = ca.vertcat(*[-Jg[nx * (k + 1): nx * (k + 2), nx * k: nx * (k + 1)] for k in range(N)])
        B = -Jg[nx:, self.nX:]
        lin = ca.Function(f"{name}_lin", [w, p], [gaps, ca.densify(A), ca.densify(B),
                                                  ca.gradient(f, w)])
        lin = compiled(lin, {**key, "function": "condensed_lin"})
        nU = nu * N
        self._w, self._p = np.zeros(w.shape[0]), np.zeros(p.shape[0])
        self._gaps = np.zeros(layout["n_gap"])
        self._A = np.zeros(nx * N * nx)                # column-major buffers
        self._B = np.zeros(nx * N * nU)
        self._grad = np.zeros(w.shape[0])
        self._lin = _bind(lin, [self._w, self._p], [self._gaps, self._A, self._B, self._grad])
        self._Ee = np.zeros((N + 1, nx, nU + 1))       # [E_k | e_k]
        self._Be = np.zeros((N, nx, nU + 1))
        self._cost_rows = np.flatnonzero(self.hx > 0)  # only the weighted states enter H
        # linear constraints on U only: rate rows (constant) and the Lyapunov row (refilled)
        rest = g[layout["n_gap"]:]
        Jr = ca.Function("Jr", [w, p], [ca.densify(ca.jacobian(rest, w)[:, self.nX:])])
        self._D = Jr(np.zeros(w.shape[0]), np.zeros(p.shape[0])).full()
        self._nrest = rest.shape[0]
        # bounded states become rows of the condensed QP: lb - X - e <= E dU <= ub - X - e
        self._srows = np.asarray(state_rows, int)
        self._nA = self._nrest + self._srows.shape[0]
        self._DA = np.zeros((self._nA, nU))
        qp = ca.conic("qp", qp_solver, {"h": ca.Sparsity.dense(nU, nU),
                                        "a": ca.Sparsity.dense(self._nA, nU)},
                      {"error_on_fail": False})
        self._q = {n: np.zeros(qp.nnz_in(i)) for i, n in enumerate(qp.name_in())}
        self._r = {n: np.zeros(qp.nnz_out(i)) for i, n in enumerate(qp.name_out())}
        self._qp_fn = qp
        self._qp = _bind(qp, [self._q[n] for n in qp.name_in()],
                         [self._r[n] for n in qp.name_out()])

    def step(self, w, p, lbx, ubx, lbg, ubg, lam_x, lam_g, lyap_a=None, u_prev=None):
        """(w + dw, lam_x, lam_g, success) for one Gauss-Newton step.

        The rate rows of g are U_0 - u_prev and U_k - U_{k-1}; the last row is lyap_a' U_0.
        ``lam_x``/``lam_g`` are full-problem multipliers (the U bounds and the rate and Lyapunov
        rows warm-start the QP); the returned ones are in the same layout.
        """
        nx, N, nX = self.nx, self.N, self.nX
        self._w[:] = w
        self._p[:] = p
        ret = self._lin()
        if ret:
            return w, lam_x, lam_g, False
        gaps, grad = self._gaps, self._grad
        nU = self.nu * N
        # dense outputs arrive column-major: A is (nx N) x nx, B is (nx N) x nU
        A = self._A.reshape(nx, N * nx).T.reshape(N, nx, nx)
        B = self._B.reshape(nU, nx * N).T.reshape(N, nx, nU)
        # condense: dX_k = E_k dU + e_k,  E_{k+1} = A_k E_k + B_k,  e_{k+1} = A_k e_k - gap_{k+1}
        Ee, Be = self._Ee, self._Be
        Ee[0, :, -1] = -gaps[:nx]
        Be[:, :, :-1] = B
        Be[:, :, -1] = -gaps[nx:].reshape(N, nx)
        for k in range(N):
            np.matmul(A[k], Ee[k], out=Ee[k + 1])          # [E|e]_{k+1} = A_k [E|e]_k + [B_k|-gap]
            Ee[k + 1] += Be[k]
        Ef = Ee[:, :, :-1].reshape(nX, nU)
        ef = Ee[:, :, -1].ravel()
        rows = self._cost_rows
        Ew = Ef[rows]
        Hc = (Ew.T * self.hx[rows]) @ Ew + self.HU     # condensed Hessian E' H_X E + H_U
        gc = Ef.T @ (grad[:nX] + self.hx * ef) + grad[nX:]
        D = self._D
        if lyap_a is not None:
            D[-1, :] = 0.0
            D[-1, :self.nu] = lyap_a
        U = w[nX:]
        rest = D @ U
        if u_prev is not None:
            rest[:self.nu] -= u_prev
        q = self._q
        nr, sr = self._nrest, self._srows
        DA = self._DA
        DA[:nr] = D
        q["h"][:] = Hc.ravel(order="F")
        q["g"][:] = gc
        q["lba"][:nr] = lbg[-nr:] - rest
        q["uba"][:nr] = ubg[-nr:] - rest
        if sr.size:
            DA[nr:] = Ef[sr]
            xs = w[sr] + ef[sr]
            q["lba"][nr:] = lbx[sr] - xs
            q["uba"][nr:] = ubx[sr] - xs
        q["a"][:] = DA.ravel(order="F")
        q["lbx"][:] = lbx[nX:] - U
        q["ubx"][:] = ubx[nX:] - U
        q["lam_x0"][:] = lam_x[nX:]
        q["lam_a0"][:nr] = lam_g[-nr:]
        ret = self._qp()
        dU = self._r["x"].copy()
        # success = the QP's solution is primal feasible (buffers carry no solver stats)
        Dd = DA @ dU
        viol = max(np.max(q["lba"] - Dd), np.max(Dd - q["uba"]), np.max(q["lbx"] - dU),
                   np.max(dU - q["ubx"]))
        ok = ret == 0 and np.all(np.isfinite(dU)) and viol <= 1e-6
        dX = Ef @ dU + ef
        lx = np.zeros_like(lam_x)
        lx[nX:] = self._r["lam_x"]
        lg = np.zeros_like(lam_g)
        lg[-nr:] = self._r["lam_a"][:nr]
        return np.concatenate([w[:nX] + dX, U + dU]), lx, lg, ok


def _bind(fn: ca.Function, ins: list, outs: list):
    """A zero-copy evaluator of ``fn`` on fixed numpy buffers; returns its call (0 = success)."""
    buf, trigger = fn.buffer()
    for i, a in enumerate(ins):
        buf.set_arg(i, memoryview(a))
    for i, a in enumerate(outs):
        buf.set_res(i, memoryview(a))

    def call():
        trigger()
        return buf.ret()
    call.buffer = buf                 # keep the buffer alive with the closure
    return call
