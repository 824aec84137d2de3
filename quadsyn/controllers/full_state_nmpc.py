"""``type: full_state_nmpc``: NMPC on the nonlinear 12-state rigid-body model.

Multiple shooting over N intervals of Ts, each integrated by ``substeps`` RK4 steps of the CasADi
model; cost on the pose error (x, y, z, yaw, the yaw error taken to the nearest copy of the
reference), on velocities, attitude and rates, and on the motor inputs' deviation from hover
(normalized by the motor range); constraints u_min <= u <= u_max and |roll|, |pitch| <=
``angle_limit_deg``. No terminal set: a terminal cost ``terminal_weight`` times the stage weights.

Solver (built once in the constructor): ``ipopt``, warm-started every sample from the shifted
previous primal and dual solution and converged to tol 1e-6. (CasADi's sqpmethod with qrqp or
osqp, tried as a real-time iteration, returned unusable steps on this problem and is not offered.)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..certificates import certificate, check
from ..models import rigid_body as rb
from ..sim.rk4 import rk4_step
from ..spec import array, choice, integer, number, option, required, vector
from .base import Family, SynthesisContext, register
from .motor_design import (
    MotorArtifact,
    MotorSpec,
    airframe_of,
    artifact_header,
    motor_constraints,
    motor_figures,
    period,
    plain,
)

# stage weights on (w_a, w_b, w_g, a, b, g, v_x, v_y, v_z, x, y, z)
DEFAULT_Q = [0.1, 0.1, 0.1, 1.0, 1.0, 5.0, 1.0, 1.0, 1.0, 10.0, 10.0, 10.0]


@dataclass(frozen=True, kw_only=True)
class FullStateSpec(MotorSpec):
    """``type: full_state_nmpc``: weights, RK4 substeps, terminal weight, angle limit, solver."""

    substeps: int = option(integer(minimum=1), 2,
                           doc="RK4 steps per sampling interval in the prediction")
    Q: np.ndarray = option(vector(12, nonnegative=True), np.array(DEFAULT_Q),
                           doc="state weight diagonal (12 rigid-body states)")
    R: np.ndarray = option(vector(4, positive=True), np.ones(4),
                           doc="input weight diagonal (4 motor thrusts)")
    terminal_weight: float = option(number(nonnegative=True), 10.0,
                                    doc="factor on Q for the terminal cost")
    angle_limit_deg: float = option(number(positive=True), 30.0,
                                    doc="bound on roll and pitch", unit="deg")
    solver: str = option(choice("ipopt"), "ipopt", doc="the NLP solver")
    max_iter: int = option(integer(minimum=1), 100, doc="NLP solver iteration limit")


def rk4_map(af: rb.Airframe, h: float, substeps: int) -> ca.Function:
    """x_{k+1} = F(x_k, u_k): ``substeps`` RK4 steps of length h / substeps."""
    x, u = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    f = ca.Function("rigid_body_f", [x, u], [rb.f_casadi(x, u, af)])
    return ca.Function("rigid_body_rk4", [x, u], [rk4_step(f, x, u, h, substeps)])


def synthesize(spec: FullStateSpec, ctx: SynthesisContext) -> dict:
    af = spec.af
    xs, us = rb.trim(af)
    F = rk4_map(af, spec.Ts, spec.substeps)
    residual = float(np.max(np.abs(np.array(F(xs, us)).ravel() - xs)))
    art = artifact_header(spec, "full_state_nmpc", heading_frame=False, angle_tightening_deg=0.0,
                          input_share={}, output_limits={})
    # hover must be a fixed point of the prediction to round-off (tolerance 1e-9, included)
    hover = check(-residual, tolerance=1e-9, residual=residual)
    cert = certificate({"hover_fixed_point": hover},
                       "The RK4 prediction keeps hover as a fixed point; no terminal set, so no "
                       "recursive-feasibility guarantee (terminal cost only).")
    cert["hover_fixed_point"] = {"passed": hover["passed"], "residual": residual}
    cert["terminal_set"] = "none (terminal cost only)"
    art.update({"substeps": spec.substeps, "Q": spec.Q, "R": spec.R,
                "terminal_weight": spec.terminal_weight,
                "max_iter": spec.max_iter, "trim": {"u_s": us}, "certificate": cert})
    return plain(art)


class FullStateNMPC:
    """The multiple-shooting NMPC; ``diagnostics`` holds solve time, iterations and status."""

    level = "motor"

    def __init__(self, artifact: dict):
        self.name = artifact["name"]
        self.period = Ts = float(artifact["Ts"])
        af = self.airframe = airframe_of(artifact)
        N = self.N = int(artifact["N"])
        self.u_s = np.asarray(artifact["trim"]["u_s"], float)
        self.u_min, self.u_max = af.u_min, af.u_max
        Q = np.asarray(artifact["Q"], float)
        R = np.asarray(artifact["R"], float) / (af.u_max - af.u_min) ** 2
        F = rk4_map(af, Ts, int(artifact["substeps"]))
        X, U = ca.SX.sym("X", 12, N + 1), ca.SX.sym("U", 4, N)
        P = ca.SX.sym("P", 16)                       # x0 (12), reference pose (4)
        xref = ca.vertcat(ca.DM.zeros(9), P[12:15])
        cost, g = 0, [X[:, 0] - P[:12]]
        for k in range(N):
            e = X[:, k] - ca.vertcat(ca.DM.zeros(5), P[15], xref[6:])
            cost += ca.sumsqr(ca.sqrt(Q) * e) + ca.sumsqr(ca.sqrt(R) * (U[:, k] - self.u_s))
            g.append(F(X[:, k], U[:, k]) - X[:, k + 1])
        e = X[:, N] - ca.vertcat(ca.DM.zeros(5), P[15], xref[6:])
        cost += artifact["terminal_weight"] * ca.sumsqr(ca.sqrt(Q) * e)
        w = ca.vertcat(ca.vec(X), ca.vec(U))
        nlp = {"x": w, "f": cost, "g": ca.vertcat(*g), "p": P}
        ang = np.deg2rad(float(artifact["angle_limit_deg"]))
        lbx_x, ubx_x = np.full((12, N + 1), -np.inf), np.full((12, N + 1), np.inf)
        lbx_x[3:5, 1:], ubx_x[3:5, 1:] = -ang, ang
        self.lbw = np.concatenate([lbx_x.T.ravel(), np.full(4 * N, af.u_min)])
        self.ubw = np.concatenate([ubx_x.T.ravel(), np.full(4 * N, af.u_max)])
        self.ng = 12 * (N + 1)
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.max_iter": int(artifact["max_iter"]), "ipopt.tol": 1e-6,
                "ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-3,
                "error_on_fail": False}
        self.solver = ca.nlpsol("full_state_nmpc", "ipopt", nlp, opts)
        self.diagnostics: dict = {}
        self.reset()

    def reset(self):
        self._w = None
        self._lam_g = None
        self._lam_x = None
        self.diagnostics = {}

    def __call__(self, t, x, ref) -> np.ndarray:
        x = np.asarray(x, float)
        p, _, _ = ref.eval(t)
        yaw = x[5] + np.angle(np.exp(1j * (p[3] - x[5])))          # nearest copy of yaw ref
        N = self.N
        if self._w is None:
            w0 = np.concatenate([np.tile(x, N + 1), np.tile(self.u_s, N)])
        else:                                                      # shift the last solution
            Xp = self._w[:12 * (N + 1)].reshape(N + 1, 12)
            Up = self._w[12 * (N + 1):].reshape(N, 4)
            w0 = np.concatenate([np.vstack([x, Xp[2:], Xp[-1:]]).ravel(),
                                 np.vstack([Up[1:], Up[-1:]]).ravel()])
        args = dict(x0=w0, p=np.concatenate([x, p[:3], [yaw]]), lbx=self.lbw, ubx=self.ubw,
                    lbg=0.0, ubg=0.0)
        if self._lam_g is not None:
            args["lam_g0"], args["lam_x0"] = self._lam_g, self._lam_x
        solver = self.solver
        tic = time.perf_counter()
        sol = solver(**args)
        elapsed = time.perf_counter() - tic
        st = solver.stats()
        w = np.array(sol["x"]).ravel()
        ok = bool(st.get("success", False))
        finite = bool(np.all(np.isfinite(w)))
        if finite:
            self._w = w
            self._lam_g, self._lam_x = sol["lam_g"], sol["lam_x"]
        # a finite iterate is applied even when IPOPT did not converge (status failed); a
        # non-finite one falls back on the previous plan's first input
        u = np.clip(self._w[12 * (N + 1):12 * (N + 1) + 4], self.u_min, self.u_max)
        self.diagnostics = {"solve_time_s": elapsed, "status": "solved" if ok else "failed",
                            "fallback": not finite,
                            "iterations": int(st.get("iter_count", -1)),
                            "solver_status": str(st.get("return_status", "")),
                            "cost": float(sol["f"])}
        return u


def build(artifact: dict) -> FullStateNMPC:
    return FullStateNMPC(artifact)


@dataclass(frozen=True, kw_only=True)
class FullStateArtifact(MotorArtifact):
    """``full_state_nmpc``'s YAML: the NLP's weights and discretisation on the 12 states."""

    substeps: int = required(integer(minimum=1), doc="RK4 substeps per interval")
    Q: list = required(array((12,)), doc="state weights")
    R: list = required(array((4,)), doc="input weights")
    terminal_weight: float = required(number(nonnegative=True), doc="terminal cost factor")
    max_iter: int = required(integer(minimum=1), doc="iteration cap")


FULL_STATE_NMPC = register(Family("full_state_nmpc", "motor", FullStateSpec, synthesize, build,
                                  artifact=FullStateArtifact, period=period,
                                  constraints=motor_constraints, figures=motor_figures))
