"""The Lyapunov-constrained NMPC controller: its solve at every control step (Drones 2023,
eq. 34-44); the family (spec, synthesis, build) is :mod:`quadsyn.controllers.lyapunov_nmpc`.

The OCP (:mod:`quadsyn.controllers.nmpc_ocp`) is multiple shooting with RK4, the reference
previewed at every node, input bounds (41), rate limits between nodes and from the last applied
input (40) and the delays handled exactly by augmenting the problem with the commands in flight
(their arrival splits the shooting intervals). The controller samples every shooting interval
h = horizon_s / steps by default (``period_s`` may be a whole multiple q of h); its history of
commands sent is kept on the grid h (a command held for q intervals is recorded q times), the
grid the OCP's ``hist`` and the delay prediction read.

The Lyapunov constraint. As printed, h_f = -mu_tilde' Gamma K4 tanh(K4^-1 K3 mu_tilde) <= 0 holds
for every mu_tilde, so it binds nothing. Here, with V = 1/2 sum_j Gamma_j mu_tilde_j^2 of the
auxiliary dynamic-compensation loop (mu_tilde = mu_c - mu), the first input must make V decrease
at least as fast as the auxiliary controller does:

    V_dot(x, u_0) <= (1 - rho) V_dot(x, u_aux)
                   = -(1 - rho) mu_tilde' Gamma K4 tanh(K4^-1 K3 mu_tilde)

V_dot(x, u_0) = sum_j Gamma_j mu_tilde_j (mu_c_dot_j - (u_0j - c_j mu_j) / m_j) is affine in u_0, so
this is one half-space a' u_0 <= b. With input delays, axis j's term is evaluated on the state
predicted at t + tau_j (when u_0j arrives). If the auxiliary input u_aux leaves the input bounds
or rate limits, b is relaxed to what the saturated u_aux achieves, so u_aux (saturated) is always
feasible; it is also the fallback when a solve fails.

``lyapunov.form: per_axis`` (the default) asks the same decrease of every axis' share of V
(:meth:`LyapunovNMPC._axis_bounds`), four bounds on u_0 whose sum is the half-space above; the
summed form (``form: sum``) lets the axis whose command is cheapest pay for the others' deficit.
Per axis, the decrease is asked twice: at the instant (V_dot_j as above) and over the period T
the command is held (the controller is sampled-data): V_j at the end of the hold no higher than
under u_aux. The hold condition is continuous in mu_tilde_j and holds an axis at mu_tilde_j = 0
at u_aux_j, where the instantaneous one asks nothing. Why both forms and both conditions were
needed, as measured on the Table 2 run: ``benchmarks/README.md`` (Lyapunov-constrained NMPC).

Deterministic by default (``deadline: iterations``): a solve has an iteration budget (RTI: one
Gauss-Newton step, ``warmup_iterations`` on a cold start; ipopt: ``max_iter``), and only a solve
that fails within it falls back, so a trajectory never depends on the machine's load; the
measured time is reported in ``solve_time_s``. ``deadline: realtime`` emulates a flight
computer's deadline: a solve slower than ``time_budget_s`` (default the control period) also
falls back to the auxiliary input (diagnostic ``late``).

Solvers (``solver:`` key), built in the constructor: ``fast`` (the default) is a real-time
iteration, one condensed Gauss-Newton SQP step per control step (:mod:`quadsyn.controllers.rti`:
linearization and condensing generated as C, DAQP for the dense QP; several steps on a cold
start). ``hessian_refresh: n`` condenses and factors the Gauss-Newton Hessian H_c every n-th
step and keeps it in between (default 5; 1: every step, the plain RTI; both are exported to C);
gradient, prediction and constraints are exact at every step, so the iteration's fixed points are
the NLP's KKT points. ``ipopt`` solves the NLP to convergence, warm-started from the shifted
solution. Their measured step times and closed-loop agreement are in ``benchmarks/README.md``
(``benchmarks/bench_nmpc.py`` regenerates them; ``benchmarks/bench_rti_parts.py`` splits a
``fast`` step into its parts).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ..errors import RecipeError
from ..models.velocity import STATE_NAMES, VelocityModel
from . import laws
from .delay import DelayPredictor
from .nmpc_ocp import OcpSpec, build_ocp, u_ref_slice
from .rti import CondensedRti
from .solver_cache import bind, compiled
from .step_functions import build_step_data, sample_times
from .warm_start import CompiledRollout

INF = 1e20
HESSIAN_REFRESH = 5      # fast: control steps between two condensed (and factored) Hessians


def feedforward(model: VelocityModel, p, dp, ddp) -> np.ndarray:
    """u_ff = M mu_ff_dot + C mu_ff with mu_ff = J^-1(psi_d) eta_d_dot (decoupled model);
    :func:`quadsyn.controllers.laws.feedforward` on the model's diagonals."""
    return laws.feedforward(model.M_diagonal, model.C_diagonal, p, dp, ddp)


class LyapunovNMPC:
    """Build the solver in the constructor; call as ``u = nmpc(t, x, ref)`` every ``period``."""

    level = "velocity"

    def __init__(self, name: str, model: VelocityModel, *, horizon_s: float, steps: int, Q, R,
                 Q_terminal=None, u_min, u_max, du_max=None, input_cost: str = "feedforward",
                 lyapunov: dict | None = None, solver: str = "fast", time_budget_s=None,
                 state_bounds: dict | None = None, period_s: float | None = None,
                 warmup_iterations: int = 20, deadline: str = "iterations",
                 cold_start: str = "rollout", warmup_tol: float = 1e-4,
                 hessian_refresh: int = HESSIAN_REFRESH):
        if model.dx != 0 or model.dy != 0:
            raise RecipeError(f"{name}: lyapunov_nmpc supports the decoupled model only "
                              "(point-of-interest offsets zero)")
        self.name, self.model = name, model
        self.N, self.h = int(steps), float(horizon_s) / int(steps)
        # the controller samples every `shift` shooting intervals (default: every interval)
        self.shift = 1 if period_s is None else max(1, int(round(period_s / self.h)))
        self.period = self.shift * self.h
        self.u_min, self.u_max = np.asarray(u_min, float), np.asarray(u_max, float)
        self.du_max = None if du_max is None else np.asarray(du_max, float)
        self.input_cost = input_cost
        self.lyap = lyapunov
        self.solver_kind = solver
        self.time_budget = self.period if time_budget_s is None else float(time_budget_s)
        # "iterations": a solve that fails within its iteration budget (RTI: warmup_iterations
        # on a cold start, one otherwise; ipopt: max_iter) falls back, so the trajectory never
        # depends on the machine's load; "realtime": a solve slower than time_budget_s also does
        if deadline not in ("iterations", "realtime"):
            raise RecipeError(f"{name}.deadline should be iterations or realtime, "
                              f"not {deadline!r}")
        self.deadline = deadline
        self.warmup, self.warmup_tol = warmup_iterations, float(warmup_tol)
        self.hessian_refresh = int(hessian_refresh)  # fast: steps between condensings of H_c
        self.cold_start = cold_start         # "rollout" (the auxiliary law flown) | "nodes"
        Qt = Q if Q_terminal is None else Q_terminal
        self.spec = OcpSpec(self.N, self.h, tuple(map(float, Q)), tuple(map(float, R)),
                            tuple(map(float, Qt)))
        nlp, self.layout = build_ocp(model, self.spec, sym=ca.SX if solver == "ipopt" else ca.MX)
        self.predictor = DelayPredictor(model, self.h) if np.any(model.delay_s > 0) else None
        self.m_diagonal, self.c_diagonal = model.M_diagonal, model.C_diagonal
        self.lyap_form = (lyapunov or {}).get("form", "per_axis")
        if lyapunov is not None:
            self.aux_gains = tuple(np.asarray(lyapunov[k], float).tolist()
                              for k in ("K1", "K2", "K3", "K4", "gamma"))
            self.rho = float(lyapunov["rho"])
        L = self.layout
        self.lbx = np.full(L["n_w"], -INF)
        self.ubx = np.full(L["n_w"], INF)
        nX = L["nx"] * (L["N"] + 1)
        # state bounds (43) on the nodes 1..N (node 0 is the measured state)
        self.state_bounds = dict(state_bounds or {})
        for name, (lo_b, hi_b) in self.state_bounds.items():
            i = STATE_NAMES.index(name)
            self.lbx[L["nx"] + i:nX:L["nx"]] = lo_b
            self.ubx[L["nx"] + i:nX:L["nx"]] = hi_b
        self.state_rows = np.flatnonzero((self.lbx[:nX] > -INF) | (self.ubx[:nX] < INF))
        self._solver = self._make_solver(nlp)
        self.lbx[nX:] = np.tile(self.u_min, self.N)
        self.ubx[nX:] = np.tile(self.u_max, self.N)
        self._lbx_k, self._ubx_k = self.lbx.copy(), self.ubx.copy()   # U_0's bounds per step
        self._nX, self._w_next = nX, np.zeros(L["n_w"])
        du = np.full(4, INF) if self.du_max is None else self.du_max
        self.lbg = np.concatenate([np.zeros(L["n_gap"]), np.tile(-du, self.N), [-INF]])
        self.ubg = np.concatenate([np.zeros(L["n_gap"]), np.tile(du, self.N), [INF]])
        k = np.arange(self.N)
        self._node_dt = np.arange(self.N + 1) * self.h
        self._input_dt = (k[:, None] * self.h + model.delay_s[None, :])   # arrival times (N, 4)
        self.sample_dt = sample_times(self._node_dt, self._input_dt, model.delay_s)
        self.diagnostics: dict = {}
        # commands sent (row 0 the latest) and the state: buffers the step data reads in place
        rows = max(self.layout["n_hist"], self.predictor.K if self.predictor else 1)
        self.history, self._x_buf = np.zeros((rows, 4)), np.zeros(8)
        self._step_data = self._make_step_data()
        self._rollout = CompiledRollout(
            model, self.h, self.N, self.layout["n_hist"],
            self.aux_gains[:4] if lyapunov is not None else None, self.u_min, self.u_max,
            self.du_max)
        self.reset()

    # -- construction ------------------------------------------------------------------------
    @property
    def hessian_varying(self) -> bool:
        """Whether the real-time iteration re-condenses its Hessian at every step (a Lyapunov
        constraint or state bounds make it vary); False for IPOPT."""
        return bool(getattr(self._solver, "varying", False))

    def _make_solver(self, nlp):
        if self.solver_kind == "ipopt":
            return ca.nlpsol("lyapunov_nmpc_ipopt", "ipopt", nlp, {
                "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                "ipopt.warm_start_init_point": "yes", "ipopt.max_iter": 200,
                "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6})
        key = {"model": self.model.to_dict(), "spec": self.spec.__dict__, "kind": "rti-gn"}
        key["state_rows"] = self.state_rows.tolist()
        return CondensedRti(nlp, self.layout, key, name="lyapunov_nmpc",
                            state_rows=self.state_rows,
                            lyapunov_row=self.lyap is not None and self.lyap_form == "sum",
                            rate_rows=self.du_max is not None,
                            hessian_refresh=self.hessian_refresh)

    def _make_step_data(self):
        """The compiled prediction / Lyapunov / feedforward / parameters of a step, bound to
        buffers (:mod:`quadsyn.controllers.step_functions`)."""
        L = self.layout
        fn = build_step_data(self.model, self.predictor, N=self.N, n_hist=L["n_hist"],
                             n_rows=self.history.shape[0], input_cost=self.input_cost,
                             lyapunov=self.aux_gains if self.lyap is not None else None,
                             rho=self.rho if self.lyap is not None else 0.0)
        key = {"model": self.model.to_dict(), "spec": self.spec.__dict__,
               "input_cost": self.input_cost, "rows": self.history.shape[0],
               "lyapunov": [self.aux_gains, self.rho] if self.lyap is not None else None,
               "function": "step_data"}
        fn = compiled(fn, key)
        nt = self.sample_dt.shape[0]
        self._ref_buf = [np.zeros((nt, 4)) for _ in range(3)]
        self._params = np.zeros(L["n_p"])
        self._b, self._u_aux, self._a = np.zeros(1), np.zeros(4), np.zeros(4)
        return bind(fn, [self._x_buf, self.history, *self._ref_buf],
                     [self._params, self._b, self._u_aux, self._a])

    def reset(self) -> None:
        L = self.layout
        self.history[:] = 0.0                 # in place: the compiled step data reads it
        self._w = None
        self._lam_x = np.zeros(L["n_w"])
        self._lam_g = np.zeros(L["n_g"])
        self._cold = True
        if self.solver_kind != "ipopt":
            self._solver.reset()
        self.diagnostics = {}

    # -- per step --------------------------------------------------------------------------
    def _lyapunov(self, t, x, ref):
        """(a, b, u_aux): the half-space a'u_0 <= b and the auxiliary input, in numpy.

        Axis j's terms come from the laws of :mod:`.laws` (eq. 25, 29-30 and the half-space)
        evaluated on the state predicted at t + tau_j: the numpy path of the functions whose
        CasADi path the controller's compiled step data runs (:mod:`.step_functions`).
        """
        if self.predictor is not None:
            X = self.predictor.predict(x, self.history[: self.predictor.K])
        else:
            X = np.tile(x, (4, 1))
        p, dp, ddp = ref.eval(t + self.model.delay_s)            # row j: t + tau_j
        k1, k2, k3, k4, G = self.aux_gains
        mu_c, dmu_c = laws.kinematic_law_rate(X[:, :4], X[:, 4:], p, dp, ddp, k1, k2)
        d = np.arange(4)                                         # axis j from row j
        a, b, u_aux = laws.lyapunov_halfspace(X[d, 4 + d], mu_c[d, d], dmu_c[d, d], k3, k4, G,
                                              self.rho, self.m_diagonal, self.c_diagonal)
        return a, float(b), u_aux

    def _axis_bounds(self, a, u_aux, u_sat, lo, hi):
        """(lo0, hi0, relaxed): the Lyapunov decrease required axis by axis, as bounds on u_0.

        With mu_tilde_j = -a_j m_j / Gamma_j, axis j's share of V is V_j = Gamma_j mu_tilde_j^2 / 2,
        mu_tilde_dot_j(u) = mu_c_dot_j - (u_j - c_j mu_j) / m_j is affine in u_j and
        mu_tilde_dot_j(u_aux) = -K4_j tanh(K3_j mu_tilde_j / K4_j) exactly. Two conditions, both
        met by u_aux:

        * at the instant: V_dot_j(u_0) <= (1 - rho) V_dot_j(u_aux), i.e.
          a_j u_0j <= a_j u_aux_j - rho V_dot_j(u_aux) (summed over j: the half-space of the
          summed form); u_0j pushes mu_j towards mu_c_j at least as hard as u_aux does;
        * over the held period T: with the hold's Euler step
          mu_tilde_j(T; u) = D_j - (T / m_j) (u_j - u_aux_j) and
          D_j = mu_tilde_j + T mu_tilde_dot_j(u_aux),
          V_j(T; u_0) - V_j(0) <= (1 - rho) (V_j(T; u_aux) - V_j(0)), i.e.
          |mu_tilde_j(T; u_0)| <= S_j = sqrt((1 - rho) D_j^2 + rho mu_tilde_j^2): the interval
          u_aux_j + (m_j / T) [D_j - S_j, D_j + S_j]: u_0j may overshoot mu_c_j by at most what
          u_aux_j leaves of mu_tilde_j.

        The first is the second's leading term in T where mu_tilde_j != 0; at mu_tilde_j = 0 it
        asks nothing, and the second holds the axis at u_aux_j. A saturated u_aux_j relaxes its
        axis to what u_sat_j achieves, so u_sat stays feasible.
        """
        k3, k4, G = (np.asarray(self.aux_gains[i]) for i in (2, 3, 4))
        m, T, rho = self.m_diagonal, self.period, self.rho
        mt = -a * m / G
        g_aux = -k4 * np.tanh(k3 * mt / k4)                  # mu_tilde_dot_j(u_aux)
        D = mt + T * g_aux                                   # mu_tilde_j(T; u_aux)
        S = np.sqrt((1.0 - rho) * D * D + rho * mt * mt)
        lo_j, hi_j = u_aux + m / T * (D - S), u_aux + m / T * (D + S)    # over the hold
        first = u_aux + rho * m * g_aux                      # = u_aux - rho V_dot_j(u_aux) / a_j
        hi_j = np.where(a > 1e-12, np.minimum(hi_j, first), hi_j)       # at the instant
        lo_j = np.where(a < -1e-12, np.maximum(lo_j, first), lo_j)
        relaxed = bool(np.any((u_sat < lo_j - 1e-12) | (u_sat > hi_j + 1e-12)))
        lo0 = np.maximum(lo, np.minimum(lo_j, u_sat))
        hi0 = np.minimum(hi, np.maximum(hi_j, u_sat))
        return lo0, hi0, relaxed

    def _box(self):
        lo, hi = self.u_min.copy(), self.u_max.copy()
        if self.du_max is not None:
            lo = np.maximum(lo, self.history[0] - self.du_max)
            hi = np.minimum(hi, self.history[0] + self.du_max)
        return lo, hi

    def __call__(self, t, x, ref):
        tic = time.perf_counter()
        # one reference evaluation and one compiled call give the prediction over the delays,
        # the Lyapunov half-space a'u_0 <= b, u_aux, the feedforward and the OCP's parameters
        P, dP, ddP = ref.eval(t + self.sample_dt)
        rb = self._ref_buf
        rb[0][:] = P
        rb[1][:] = dP
        rb[2][:] = ddP
        self._x_buf[:] = x
        if self._step_data():
            raise RuntimeError(f"{self.name}: the step-data function failed")
        params, a = self._params, self._a
        lo, hi = self._box()
        relaxed = False
        u_sat = None
        lo0, hi0 = lo, hi                                    # the bounds of U_0
        ubg = self.ubg
        ubg[-1] = INF                                        # the summed row (form: sum only)
        if self.lyap is not None:
            b, u_aux = float(self._b[0]), self._u_aux
            u_sat = np.minimum(np.maximum(u_aux, lo), hi)
            if self.lyap_form == "per_axis":
                lo0, hi0, relaxed = self._axis_bounds(a, u_aux, u_sat, lo, hi)
            else:
                if np.any(np.abs(u_sat - u_aux) > 1e-9) and a @ u_sat > b:
                    b = float(a @ u_sat) + 1e-9 * (1.0 + abs(b))   # keep u_aux (saturated) feasible
                    relaxed = True
                ubg[-1] = b
        nX = self._nX
        np.maximum(self.u_min, lo0, out=self._lbx_k[nX:nX + 4])
        np.minimum(self.u_max, hi0, out=self._ubx_k[nX:nX + 4])
        tic_solve = time.perf_counter()              # the cold guess counts as solver time
        if self._w is None:
            u_ref = params[u_ref_slice(self.layout)].reshape(self.N, 4)
            if self.cold_start == "rollout":
                n, nh = self.N + 1, self.layout["n_hist"]
                X, U = self._rollout.guess(np.asarray(x, float), self.history[:nh], P[:n],
                                           dP[:n], ddP[:n], u_ref)
                self._w = np.concatenate([X.ravel(), U.ravel()])
            else:
                self._w = self._initial_guess(x, u_ref)
        w, lam_x, lam_g, iters = self._solve(params, ubg, a)
        solve_time = time.perf_counter() - tic_solve
        elapsed = time.perf_counter() - tic
        ok = w is not None and bool(np.isfinite(w).all())
        if ok:
            u0 = w[nX:nX + 4]
            ok = bool((u0 >= lo0 - 1e-6).all() and (u0 <= hi0 + 1e-6).all())
            if ok and self.lyap is not None and self.lyap_form == "sum":
                ok = a @ u0 <= ubg[-1] + 1e-6 * (1.0 + abs(ubg[-1]))
        late = self.deadline == "realtime" and elapsed > self.time_budget
        fallback = not ok or late
        if fallback:
            u = u_sat if u_sat is not None else np.clip(self.history[0], lo, hi)
            self._w = None                                    # re-initialize next step
            self._lam_x[:] = 0.0
            self._lam_g[:] = 0.0
            self._cold = True
            if self.solver_kind != "ipopt":
                self._solver.reset()
        else:
            u = np.minimum(np.maximum(u0, lo0), hi0)
            self._w = self._shift(w)
            if lam_x is not None:
                self._lam_x, self._lam_g = lam_x, lam_g
            self._cold = False
        # active: the applied input sits on the half-space (to solver tolerance)
        n_axes = 0
        if self.lyap is not None and self.lyap_form == "per_axis":
            if not fallback:
                n_axes = int(np.count_nonzero(((hi0 < hi - 1e-9) & (u >= hi0 - 1e-6))
                                              | ((lo0 > lo + 1e-9) & (u <= lo0 + 1e-6))))
            active = n_axes > 0
        else:
            active = bool(self.lyap is not None and not fallback
                          and a @ u >= ubg[-1] - 1e-6 * (1.0 + abs(ubg[-1])))
        status = "failed" if not ok else "over_budget" if fallback else "solved"
        self.diagnostics = {"solve_time_s": solve_time, "iterations": int(iters), "status": status,
                            "fallback": fallback, "late": late,
                            "lyapunov_active": active, "lyapunov_active_axes": n_axes,
                            "lyapunov_relaxed": relaxed,
                            "input_saturated": bool((u <= lo + 1e-9).any() or
                                                    (u >= hi - 1e-9).any())}
        # the history is on the OCP's grid h (the predictor's and the OCP's ``hist`` read it so):
        # a command held for ``shift`` intervals counts as sent at each of them
        q = self.shift
        hist = self.history
        hist[q:] = hist[:-q]
        hist[:q] = u
        return u.copy()

    def _initial_guess(self, x, u_ref):
        L = self.layout
        X = np.tile(x, (L["N"] + 1, 1))
        return np.concatenate([X.ravel(), np.clip(u_ref, self.u_min, self.u_max).ravel()])

    def _shift(self, w):
        """Warm start for the next sample: the solution moved ``shift`` nodes ahead (written
        into one buffer, which the next step reads as its guess)."""
        nx, nu, N = 8, 4, self.N
        nX, q = nx * (N + 1), self.shift
        out = self._w_next
        out[:nX - q * nx] = w[q * nx:nX]                       # X_q .. X_N
        out[nX:nX + (N - q) * nu] = w[nX + q * nu:]           # U_q .. U_{N-1}
        for i in range(q):                                     # the last node repeated
            out[nX - (i + 1) * nx:nX - i * nx] = w[nX - nx:nX]
            out[out.shape[0] - (i + 1) * nu:out.shape[0] - i * nu] = w[-nu:]
        return out

    def _solve(self, params, ubg, lyap_a):
        args = dict(x0=self._w, p=params, lbx=self._lbx_k, ubx=self._ubx_k, lbg=self.lbg, ubg=ubg,
                    lam_x0=self._lam_x, lam_g0=self._lam_g)
        try:
            if self.solver_kind == "ipopt":
                r = self._solver(**args)
                iters = int(self._solver.stats().get("iter_count", -1))
                if not self._solver.stats().get("success", False):
                    return None, None, None, iters
                return (np.array(r["x"]).ravel(), np.array(r["lam_x"]).ravel(),
                        np.array(r["lam_g"]).ravel(), iters)
            # real-time iteration: one SQP step per control step; on a cold start up to
            # `warmup` steps, until the input step is below warmup_tol (an iteration budget)
            n = self.warmup if self._cold else 1
            w = self._w
            nX = self._nX
            for i in range(n):
                w_new, ok = self._solver.step(w, params, self._lbx_k, self._ubx_k, self.lbg,
                                              ubg, lyap_a, self.history[0])
                if not ok:
                    return None, None, None, i + 1
                if n > 1:
                    moved = float(np.max(np.abs(w_new[nX:] - w[nX:])))
                    if moved < self.warmup_tol:
                        return w_new, None, None, i + 1
                w = w_new
            return w, None, None, n
        except RuntimeError:
            return None, None, None, 0
