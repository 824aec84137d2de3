"""``type: linear_mpc``: four decoupled linear MPCs (x, y, z, yaw) flying the rigid-body plant.

Each subsystem solves, every Ts, the condensed QP in the delta formulation around its
steady-state target (x_s, u_s)::

    min  sum_{k<N} dx_k' Q dx_k + du_k' R du_k + dx_N' P dx_N
    s.t. dx_{k+1} = A dx_k + B du_k,   dx_0 = x - x_s,
         u_lo <= u_s + du_k <= u_hi,   H_x (x_s + dx_k) <= h_x  (k = 1..N-1),
         H_f dx_N <= lam h_f                                     (terminal set)

with P the LQR Riccati matrix and {H_f x <= h_f} the maximal invariant set of the LQR loop.
The target solves [[I - A, -B], [C, 0]] [x_s; u_s] = [B d; r]; it is affine in r, so the
constraints restrict r to an interval and the least-violation target is r clipped into it.
For a target away from the origin of the constraints the terminal set is scaled by
lam = min_i (c_i - shift_i) / c_i <= 1, which keeps it invariant (the loop is linear) and
admissible for the shifted constraints; only vectors change from step to step.

The QP matrices are constant: the QP solver is built once in the constructor with them and each
step passes only the linear term and the bounds. ``solver: daqp`` (the default) calls DAQP through
its own Python API (``daqp.Model``, warm-started from its previous working set); the other
solvers go through CasADi's ``conic`` interface (warm-started with the shifted plan and the
previous multipliers).

When x_0 lies outside the MPC's feasible set (the N-step set from which the terminal set can be
reached, e.g. a start too far away for N Ts seconds under the angle limit, or a state pushed out
by the nonlinearity), the same QP is solved again without the terminal constraint, keeping the
state and input constraints (diagnostic ``<sub>_terminal_relaxed``, status ``relaxed``); only if
that fails too is the saturated LQR law applied (``<sub>_lqr_fallback``, status ``failed``,
``fallback``). Either counts as a solver failure in the metrics. A step's ``status`` is that of
its worst subsystem, ``solve_time_s`` and ``iterations`` the sums over the four QPs.
"""

from __future__ import annotations

import time

import numpy as np

from ..models import rigid_body as rb
from .base import Family, SynthesisContext, register
from .motor_design import (
    SUBS,
    LinearMotorArtifact,
    LinearMotorSpec,
    airframe_of,
    motor_constraints,
    motor_figures,
    period,
    synthesize_linear,
)
from .qp_solvers import INF as _INF
from .qp_solvers import ConicQP, dense_qp


def condensed(A, B, N):
    """Phi (N n, n), Gamma (N n, N m) with [x_1; ...; x_N] = Phi x_0 + Gamma [u_0; ...]."""
    n, m = B.shape
    Phi = np.vstack([np.linalg.matrix_power(A, k) for k in range(1, N + 1)])
    Gam = np.zeros((N * n, N * m))
    for k in range(N):                    # x_{k+1} = sum_{j<=k} A^(k-j) B u_j
        for j in range(k + 1):
            Gam[k * n:(k + 1) * n, j * m:(j + 1) * m] = np.linalg.matrix_power(A, k - j) @ B
    return Phi, Gam


def steady_state_map(A, B, C):
    """(x_s, u_s) = M [r; d]: the solution of [[I - A, -B], [C, 0]] [x_s; u_s] = [B d; r]."""
    n, m = B.shape
    S = np.block([[np.eye(n) - A, -B], [C, np.zeros((C.shape[0], m))]])
    rhs = np.zeros((n + C.shape[0], C.shape[0] + m))
    rhs[n:, :C.shape[0]] = np.eye(C.shape[0])          # r
    rhs[:n, C.shape[0]:] = B                            # B d
    return np.linalg.solve(S, rhs)


class SubsystemMPC:
    """The QP of one subsystem, built once; ``solve(x, r, d)`` returns the input deviation.

    Parameters
    ----------
    sub : dict
        One ``subsystems`` entry of the artifact (A, B, C, Q, R, P, K, input bounds, state
        constraints, terminal set, input scale).
    N : int
    solver : str
        ``daqp`` (through DAQP's own Python API) or another CasADi conic plugin.
    via_casadi : bool
        Solve with DAQP through CasADi's conic interface instead (the former path, kept for
        the benchmark and the test that both give the same inputs).
    """

    def __init__(self, sub: dict, N: int, solver: str = "daqp", via_casadi: bool = False):
        A, B, C = (np.asarray(sub[k], float) for k in ("A", "B", "C"))
        Q, R, P = (np.asarray(sub[k], float) for k in ("Q", "R", "P"))
        self.A, self.B, self.C, self.K = A, B, C, np.asarray(sub["K"], float)
        self.scale = float(sub["input_scale"])
        self.lo, self.hi = (float(v) for v in sub["input_bounds"])
        self.Hx = np.asarray(sub["state_constraints"]["A"], float).reshape(-1, A.shape[0])
        self.hx = np.asarray(sub["state_constraints"]["b"], float)
        self.Hf = np.asarray(sub["terminal_set"]["A"], float)
        self.hf = np.asarray(sub["terminal_set"]["b"], float)
        self.N, self.n = N, A.shape[0]
        n = self.n
        Bs = B * self.scale                                  # the QP works on du / scale
        Rs = R * self.scale ** 2
        Phi, Gam = condensed(A, Bs, N)
        Qbar = np.kron(np.eye(N), Q)
        Qbar[-n:, -n:] = P
        H = Gam.T @ Qbar @ Gam + np.kron(np.eye(N), Rs)      # 1/2 U'HU + g'U, times 2
        self.G = Gam.T @ Qbar @ Phi                         # g = G dx_0
        rows_x = [self.Hx @ Gam[k * n:(k + 1) * n] for k in range(N - 1)]
        rows_f = self.Hf @ Gam[(N - 1) * n:]
        self._Ax = np.vstack(rows_x) if rows_x and self.Hx.size else np.zeros((0, N))
        self.PhiX = np.vstack([self.Hx @ Phi[k * n:(k + 1) * n] for k in range(N - 1)]) \
            if self._Ax.shape[0] else np.zeros((0, n))
        self.PhiF = self.Hf @ Phi[(N - 1) * n:]
        Acon = np.vstack([self._Ax, rows_f])
        self.n_con = Acon.shape[0]
        self.qp_matrices = (2 * H, Acon)                     # kept for C export
        self.qp = dense_qp(2 * H, Acon, solver, via_casadi)
        self.ss_map = steady_state_map(A, B, C)
        self.target_rows = self._target_rows()
        # the constraints of the terminal-set computation: rows c'(x, u) <= c in (dx, du)
        self.lam_rows = np.concatenate([self.hx, [self.hi, -self.lo]])
        self.reset()

    def reset(self):
        self._U = np.zeros(self.N)
        self.qp.reset()

    def _target_rows(self):
        """The target's constraints as a r <= c0 - b d (H_x x_s <= h_x, lo <= u_s <= hi)."""
        n = self.n
        M = self.ss_map
        G = np.vstack([np.column_stack([self.Hx, np.zeros((self.Hx.shape[0], 1))]),
                       np.eye(n + 1)[n], -np.eye(n + 1)[n]]) if self.Hx.size else \
            np.vstack([np.eye(n + 1)[n], -np.eye(n + 1)[n]])
        g = np.concatenate([self.hx, [self.hi, -self.lo]])
        return G @ M[:, 0], g, G @ M[:, 1]

    def target(self, r: float, d: float = 0.0):
        """Steady-state target (x_s, u_s, reachable) for output r and input disturbance d."""
        n = self.n
        M = self.ss_map
        base, slope = M[:, 1] * d, M[:, 0]                   # [x_s; u_s] = base + slope r
        a, c0, b = self.target_rows
        c = c0 - b * d                                       # a r <= c, each row affine in r
        up, dn, flat = a > 1e-12, a < -1e-12, np.abs(a) <= 1e-12
        feasible = bool(np.all(c[flat] >= -1e-12))
        r_hi = float(np.min(c[up] / a[up])) if up.any() else np.inf
        r_lo = float(np.max(c[dn] / a[dn])) if dn.any() else -np.inf
        reachable = feasible and r_lo <= r <= r_hi
        r_eff = min(max(r, r_lo), r_hi) if r_lo <= r_hi else r
        z = base + slope * r_eff
        xs, us = z[:n], float(z[n])
        if not feasible or r_lo > r_hi:                     # no admissible steady state at all
            us = min(max(us, self.lo), self.hi)
        return xs, us, reachable

    def terminal_scale(self, xs, us) -> float:
        """lam = min_i (c_i - shift_i) / c_i over the constraints the terminal set was built in."""
        shift = np.concatenate([self.Hx @ xs if self.Hx.size else [], [us, -us]])
        lam = np.min((self.lam_rows - shift) / self.lam_rows)
        return float(np.clip(lam, 0.0, 1.0))

    def qp_vectors(self, x, r: float, d: float = 0.0) -> dict:
        """The step's QP vectors: g, lbx, ubx, the row bounds ub_x (state rows) and ub_f
        (terminal rows), with the target (xs, us, reachable), lam and dx0 they come from."""
        xs, us, reachable = self.target(r, d)
        lam = self.terminal_scale(xs, us)
        dx0 = np.asarray(x, float) - xs
        g = 2 * self.G @ dx0
        ub_x = (np.tile(self.hx, self.N - 1) - np.tile(self.Hx @ xs, self.N - 1)
                - self.PhiX @ dx0) if self._Ax.shape[0] else np.zeros(0)
        ub_f = lam * self.hf - self.PhiF @ dx0
        return {"g": g, "lbx": np.full(self.N, (self.lo - us) / self.scale),
                "ubx": np.full(self.N, (self.hi - us) / self.scale), "ub_x": ub_x, "ub_f": ub_f,
                "xs": xs, "us": us, "reachable": reachable, "lam": lam, "dx0": dx0}

    def solve(self, x, r: float, d: float = 0.0) -> tuple[float, dict]:
        """Return (u, info): the subsystem input (deviation from hover) and solver info."""
        v = self.qp_vectors(x, r, d)
        g, lbx, ubx, ub_x, ub_f = v["g"], v["lbx"], v["ubx"], v["ub_x"], v["ub_f"]
        us, lam, reachable, dx0 = v["us"], v["lam"], v["reachable"], v["dx0"]
        uba = np.concatenate([ub_x, ub_f])
        x0 = np.clip(np.append(self._U[1:], self._U[-1]), lbx, ubx)   # the shifted plan
        kw = {"x0": x0} if isinstance(self.qp, ConicQP) else {}
        tic = time.perf_counter()
        U, _, ok, solver_status, iters = self.qp.solve(g, lbx, ubx, -_INF, uba, **kw)
        relaxed = False
        if not ok:
            # x_0 outside the feasible set (N steps are too few to reach the terminal set):
            # drop the terminal constraint and keep the state and input constraints, which
            # loses the recursive-feasibility guarantee for this step but not the limits
            uba = np.concatenate([ub_x, np.full(ub_f.shape, _INF)])
            U, _, ok, solver_status, iters = self.qp.solve(g, lbx, ubx, -_INF, uba, warm=False,
                                                           **kw)
            ok = relaxed = ok
            self.qp.reset()                      # its working set is no start for the full QP
        elapsed = time.perf_counter() - tic
        if ok:
            self._U = U
            du = U[0] * self.scale
        else:                                    # fall back on the saturated LQR law
            du = float(np.clip(self.K @ dx0, self.lo - us, self.hi - us)[0])
            self.reset()
        u = float(np.clip(us + du, self.lo, self.hi))
        status = "failed" if not ok else "relaxed" if relaxed else "solved"
        return u, {"solve_time_s": elapsed, "status": status, "fallback": not ok,
                   "terminal_relaxed": relaxed, "lqr_fallback": not ok,
                   "solver_status": solver_status, "reachable": reachable,
                   "terminal_scale": lam, "iterations": iters}


def subsystem_states(x: np.ndarray, heading: bool) -> dict:
    """The four subsystem states from the 12-state plant state (heading frame if asked)."""
    xh = rb.heading_frame(x) if heading else np.asarray(x, float)
    return {s: xh[list(rb.SUBSYSTEMS[s][0])] for s in SUBS}


def subsystem_references(x: np.ndarray, p: np.ndarray, heading: bool) -> dict:
    """Outputs per subsystem: position in the (heading) frame, and yaw unwrapped near x."""
    pxy = np.asarray(p[:2], float)
    if heading:
        c, s = np.cos(x[5]), np.sin(x[5])
        pxy = np.array([[c, s], [-s, c]]) @ pxy
    yaw = x[5] + np.angle(np.exp(1j * (p[3] - x[5])))      # nearest copy of the reference
    return {"x": pxy[0], "y": pxy[1], "z": float(p[2]), "yaw": float(yaw)}


class LinearMPC:
    """The four subsystem MPCs merged into motor commands u = u_s + T^-1 dv."""

    level = "motor"

    def __init__(self, artifact: dict):
        self.name = artifact["name"]
        self.period = float(artifact["Ts"])
        self.heading = bool(artifact["heading_frame"])
        self.airframe = airframe_of(artifact)
        self.u_hover = np.asarray(artifact["trim"]["u_s"], float)
        self.Tinv = np.linalg.inv(np.asarray(artifact["T"], float))
        self.u_min, self.u_max = self.airframe.u_min, self.airframe.u_max
        self.mpcs = {s: SubsystemMPC(artifact["subsystems"][s], int(artifact["N"]),
                                     artifact["solver"]) for s in SUBS}
        self.diagnostics: dict = {}

    def reset(self):
        for m in self.mpcs.values():
            m.reset()
        self.diagnostics = {}

    def _compute(self, t, x, ref, d: dict, zs: dict | None = None) -> np.ndarray:
        p, _, _ = ref.eval(t)
        states = subsystem_states(x, self.heading)
        if zs:
            states.update(zs)
        refs = subsystem_references(x, p, self.heading)
        dv = np.zeros(4)
        diag = {"solve_time_s": 0.0, "status": "solved", "fallback": False, "iterations": 0}
        for s in SUBS:
            j = rb.SUBSYSTEMS[s][1]
            dv[j], info = self.mpcs[s].solve(states[s], refs[s], d.get(s, 0.0))
            diag["solve_time_s"] += info["solve_time_s"]
            # -1: the QP solver does not report its iterations (DAQP); then neither does the sum
            diag["iterations"] = -1 if min(diag["iterations"], info["iterations"]) < 0 \
                else diag["iterations"] + info["iterations"]
            diag["fallback"] |= info["fallback"]
            # the step's status is its worst subsystem's: failed, then relaxed, then solved
            if info["status"] == "failed" or (info["status"] == "relaxed"
                                              and diag["status"] == "solved"):
                diag["status"] = info["status"]
            for k in ("status", "solve_time_s", "iterations", "terminal_scale", "reachable",
                      "terminal_relaxed", "lqr_fallback"):
                diag[f"{s}_{k}"] = info[k]
        u = np.clip(self.u_hover + self.Tinv @ dv, self.u_min, self.u_max)
        self.last_dv = dv
        self.diagnostics = diag
        return u

    def __call__(self, t, x, ref) -> np.ndarray:
        return self._compute(t, np.asarray(x, float), ref, {})


def synthesize(spec: LinearMotorSpec, ctx: SynthesisContext) -> dict:
    """Synthesis of ``type: linear_mpc`` (see :mod:`quadsyn.controllers.motor_design`)."""
    return synthesize_linear(spec, ctx.key, "linear_mpc")


def build(artifact: dict) -> LinearMPC:
    return LinearMPC(artifact)


def export(artifact, controller, folder):
    from ..export.linear_mpc import export_linear_mpc
    return export_linear_mpc(artifact, controller, folder)


LINEAR_MPC = register(Family("linear_mpc", "motor", LinearMotorSpec, synthesize, build,
                             artifact=LinearMotorArtifact, period=period, export=export,
                             constraints=motor_constraints, figures=motor_figures))
