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

import casadi as ca
import numpy as np

from ..checks import check_choice, check_float, check_int, check_keys, check_vector
from ..models import rigid_body as rb
from ..sim.rk4 import rk4_step
from .base import Family, register
from .motor_design import airframe_of, artifact_header, motor_constraints, motor_figures, plain

KEYS = ("name", "type", "airframe", "Ts", "N", "substeps", "Q", "R", "terminal_weight",
        "angle_limit_deg", "solver", "max_iter")
# stage weights on (w_a, w_b, w_g, a, b, g, v_x, v_y, v_z, x, y, z)
DEFAULT_Q = [0.1, 0.1, 0.1, 1.0, 1.0, 5.0, 1.0, 1.0, 1.0, 10.0, 10.0, 10.0]


def parse(spec: dict, key: str) -> dict:
    spec = check_keys(spec, key, KEYS, required=("name", "type"))
    af = rb.airframe_from_spec(spec.get("airframe", "default"), f"{key}.airframe")
    rb.trim(af, key=f"{key}.airframe")                  # refuse an airframe that cannot hover
    return {"name": str(spec["name"]), "type": spec["type"], "airframe": af,
            "airframe_spec": spec.get("airframe", "default"),
            "Ts": check_float(spec.get("Ts", 0.2), f"{key}.Ts", positive=True),
            "N": check_int(spec.get("N", 20), f"{key}.N", minimum=1),
            "substeps": check_int(spec.get("substeps", 2), f"{key}.substeps", minimum=1),
            "Q": check_vector(spec.get("Q", DEFAULT_Q), f"{key}.Q", 12, nonnegative=True),
            "R": check_vector(spec.get("R", 1.0), f"{key}.R", 4, positive=True),
            "terminal_weight": check_float(spec.get("terminal_weight", 10.0),
                                           f"{key}.terminal_weight", nonnegative=True),
            "angle_limit_deg": check_float(spec.get("angle_limit_deg", 30.0),
                                           f"{key}.angle_limit_deg", positive=True),
            "solver": check_choice(spec.get("solver", "ipopt"), f"{key}.solver", ("ipopt",)),
            "max_iter": check_int(spec.get("max_iter", 100), f"{key}.max_iter", minimum=1)}


def rk4_map(af: rb.Airframe, h: float, substeps: int) -> ca.Function:
    """x_{k+1} = F(x_k, u_k): ``substeps`` RK4 steps of length h / substeps."""
    x, u = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    f = ca.Function("rigid_body_f", [x, u], [rb.f_casadi(x, u, af)])
    return ca.Function("rigid_body_rk4", [x, u], [rk4_step(f, x, u, h, substeps)])


def synthesize(spec: dict, key: str, context=None) -> dict:
    p = parse(spec, key)
    af = p["airframe"]
    xs, us = rb.trim(af)
    F = rk4_map(af, p["Ts"], p["substeps"])
    residual = float(np.max(np.abs(np.array(F(xs, us)).ravel() - xs)))
    art = artifact_header({**p, "heading_frame": False, "angle_tightening_deg": 0.0,
                           "input_share": {}, "output_limits": {}})
    art.update({"substeps": p["substeps"], "Q": p["Q"], "R": p["R"],
                "terminal_weight": p["terminal_weight"],
                "max_iter": p["max_iter"], "trim": {"u_s": us},
                "certificate": {"hover_fixed_point": {"passed": residual < 1e-9,
                                                      "residual": residual},
                                "terminal_set": "none (terminal cost only)",
                                "checks": {"hover_fixed_point": {"passed": residual < 1e-9,
                                                                 "margin": 1e-9 - residual}},
                                "guarantee": ("The RK4 prediction keeps hover as a fixed point; "
                                              "no terminal set, so no recursive-feasibility "
                                              "guarantee (terminal cost only)."),
                                "passed": residual < 1e-9}})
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


def build(artifact: dict, context=None) -> FullStateNMPC:
    return FullStateNMPC(artifact)


FULL_STATE_NMPC = register(Family(spec=None, type="full_state_nmpc", level="motor",
                                          synthesize=synthesize, build=build,
                                          constraints=motor_constraints, figures=motor_figures))
