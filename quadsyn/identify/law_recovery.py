"""Recovering the tracking law a closed-loop flight flew, from its log (eq. 25, eq. 29-30).

A cascaded tracking flight logs the pose eta, the body velocity mu, the desired trajectory
eta_d (and perhaps its rate), the command sent mu_ref and perhaps the kinematic command mu_c.
:func:`recover_law` fits, by robust nonlinear least squares (``scipy.optimize.least_squares``
with the ``soft_l1`` loss, then the redescending ``cauchy`` loss, so a transient of the flight
code at the start or a few glitches do not bias it):

- the kinematic law, eq. 25: mu_c = J^-1(psi) [eta_d_dot + K2 tanh(K2^-1 K1 eta_tilde)], K1, K2
  per axis, on the pose of sample k and of sample k-1 (the lower residual is kept and named).
  Rotated into the world frame with the same yaw, eq. 25 is one scalar law per axis,
  w_i - eta_d_dot_i = K2_i tanh(K1_i eta_tilde_i / K2_i) with w = J(psi) mu_c, fitted per axis;
  the residual is reported against the logged mu_c (body frame);
- the compensation, eq. 29-30: mu_ref_j = M_j (mu_c_dot_j + K4_j tanh(K3_j (mu_c_j - mu_j) / K4_j))
  + C_j d_j with d = mu (``damping: measured``) or d = mu_c (``commanded``), and mu_c_dot the
  backward difference (mu_c_k - mu_c_{k-1}) / period_s (0 at the first sample) or the exact
  rate of eq. 25 (the chain rule with the recovered K1, K2), for each of the four structures;
  the lowest residual wins.

With the kinematic command logged both stages are fitted apart (the compensation on the logged
mu_c, per axis). Without it only mu_ref can be fitted: all the gains at once against mu_ref (the
kinematic stage then has no residual of its own; the result says so). When mu_ref equals the
logged mu_c (or, without mu_c, follows eq. 25 alone) the flight flew the kinematic law and there
is no compensation to recover.

Recovery rule: a stage is ``recovered`` only when, on every axis, the 99th percentile of
|residual| is at most ``threshold`` (5 %) of the 99th percentile of |logged signal| (mu_c for
the kinematic stage, mu_ref for the compensation). The rule is written into the result.

Standard errors come from the Gauss-Newton covariance on the samples the robust loss keeps
(|r| <= 3 robust sigmas), assuming independent residuals (time correlation makes them
optimistic). A parameter is flagged not identifiable when its relative standard error exceeds
10 % or, for the saturations K2 and K4, when the tanh stays linear over the log (|argument| p99
below 0.1): then only what the linear regime sees is identified (K1 for eq. 25; M K3 for
eq. 29), and the result says so. Between 0.1 and 0.3 the saturation rests on tanh's curvature
alone: it is kept when its standard error allows (a noise-free log), with a note.
"""

from __future__ import annotations

import numpy as np

from ..controllers.laws import jacobian_apply, kinematic_law, kinematic_law_rate, pose_error
from ..errors import LogError
from ..logs.flightlog import FlightLog
from .robust_fit import robust_fit, robust_stderr, std_errors, trimmed_lstsq

THRESHOLD = 0.05            # p99 |residual| <= 5 % of p99 |logged signal| on every axis
RULE = ("recovered when, on every axis, the 99th percentile of |residual| is at most "
        "{pct:g} % of the 99th percentile of |logged signal| (mu_c for the kinematic stage, "
        "mu_ref for the compensation)")
LINEAR_TANH = 0.1           # |argument| p99 below this: tanh(a) within 0.3 % of a (linear)
WEAK_TANH = 0.3             # below this the saturation rests on tanh's curvature alone (noted)
REL_SE_MAX = 0.1            # relative standard error above this: not identifiable
JOINT_NFEV = 300            # per pass of a 24-parameter fit (converging ones take < 150)
WORLD_AXES = ("x", "y", "z", "psi")
BODY_AXES = ("u_l", "u_m", "u_n", "omega")
DAMPING = ("measured", "commanded")
DERIVATIVES = ("backward_difference", "exact")
STATE_SAMPLES = ("k", "k-1")


# -- residual figures ---------------------------------------------------------------------
def residual_stats(residual: np.ndarray, logged: np.ndarray, threshold: float = THRESHOLD,
                   axes=BODY_AXES) -> dict:
    """Per axis: rms, p99 and max |r|, rms relative to the logged signal's rms, p99 |logged|,
    p99 ratio, and whether the axis passes the rule; plus the worst axis and ``recovered``."""
    r, y = np.abs(residual), np.abs(logged)
    out = {}
    for j, a in enumerate(axes):
        rms_y = float(np.sqrt(np.mean(y[:, j] ** 2)))
        p99_y = float(np.percentile(y[:, j], 99))
        p99 = float(np.percentile(r[:, j], 99))
        rms = float(np.sqrt(np.mean(r[:, j] ** 2)))
        ratio = p99 / p99_y if p99_y > 0 else (0.0 if p99 == 0 else np.inf)
        out[a] = {"rms": rms, "p99": p99, "max": float(r[:, j].max()),
                  "rms_relative": rms / rms_y if rms_y > 0 else float(rms > 0) * np.inf,
                  "p99_logged": p99_y, "p99_ratio": float(ratio),
                  "passed": bool(ratio <= threshold)}
    worst = max(axes, key=lambda a: out[a]["p99_ratio"])
    return {"axes": out, "worst_axis": worst, "worst_p99_ratio": out[worst]["p99_ratio"],
            "recovered": all(out[a]["passed"] for a in axes)}


def _score(stats: dict) -> float:
    """One number to rank candidates (structures, state samples): the mean over the axes of the
    rule's statistic, p99 |residual| / p99 |logged| (robust to a few glitches, as the rule)."""
    return float(np.mean([v["p99_ratio"] for v in stats["axes"].values()]))


def _p99(a) -> float:
    return float(np.percentile(np.abs(a), 99))


# -- the desired trajectory ---------------------------------------------------------------
def desired_signals(log: FlightLog) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """(eta_d, eta_d_dot, eta_d_ddot, how the rate was obtained) at the log's samples."""
    from ..sim.references import desired_reference
    if log.desired is None:
        raise LogError(f"{log.source}: has no desired trajectory (map x_d, y_d, z_d, psi_d): "
                       "a tracking law cannot be recovered without it")
    p, dp, ddp = desired_reference(log).eval(log.t)
    if log.desired_rate is not None:
        return p, np.array(log.desired_rate, float), ddp, "logged (x_d_dot .. psi_d_dot)"
    return p, dp, ddp, "derivative of the desired trajectory (cubic spline on the log's time)"


def _state_at(log: FlightLog, which: str) -> tuple[np.ndarray, np.ndarray]:
    """(eta, mu) the law saw at sample k: sample k, or sample k-1 (sample 0 for k = 0)."""
    if which == "k":
        return log.eta, log.mu
    idx = np.concatenate([[0], np.arange(log.n - 1)])
    return log.eta[idx], log.mu[idx]


def _saturation_notes(name, axes, ident, arg, rel_se, what, linear_part) -> list[str]:
    """What the result says about a tanh saturation (K2, K4) per axis: not identified (only
    ``linear_part(i)`` is), or resting on tanh's curvature alone."""
    notes = []
    for i, a in enumerate(axes):
        if not ident[i]:
            notes.append(f"{name}[{a}] not identified: {what} p99 = {arg[i]:.3g}, relative "
                         f"stderr {rel_se[i]:.3g}; tanh is (nearly) linear there and only "
                         f"{linear_part(i)} is identified")
        elif arg[i] < WEAK_TANH:
            notes.append(f"{name}[{a}] rests on tanh's curvature alone ({what} p99 = "
                         f"{arg[i]:.3g}); identified here only because the residual is small "
                         f"(relative stderr {rel_se[i]:.3g})")
    return notes


# -- eq. 25 -------------------------------------------------------------------------------
def _kinematic_axis(e: np.ndarray, y: np.ndarray):
    """K1, K2 (and the covariance of their logs) of y = K2 tanh(K1 e / K2), robustly."""
    floor = 1e-9 + 1e-6 * float(np.sqrt(np.mean(y ** 2)))
    fun = lambda th: np.exp(th[1]) * np.tanh(np.exp(th[0] - th[1]) * e) - y   # eq. 25, axis i
    small = np.abs(e) <= np.percentile(np.abs(e), 50)        # where tanh is nearly linear
    k1 = float(trimmed_lstsq(e[small, None], y[small])[0]) if np.any(e[small]) else 1.0
    k1 = k1 if k1 > 0 else 1.0
    top = max(_p99(y), 1e-6)
    starts = [np.log([k1, f * top]) for f in (1.5, 5.0, 50.0)]
    theta, scale = robust_fit(fun, starts, floor)
    return np.exp(theta), robust_stderr(fun, theta, scale)


def kinematic_command(eta, eta_d, deta_d, K1, K2) -> np.ndarray:
    """Eq. 25 at every sample (body frame)."""
    return kinematic_law(eta, eta_d, deta_d, K1, K2)


def fit_kinematic(log: FlightLog, target: np.ndarray, desired, threshold: float,
                  against: str) -> dict:
    """Eq. 25 fitted to ``target`` (the logged mu_c, or mu_ref for a pure kinematic law), on the
    state of sample k and of k-1; the lower residual is kept."""
    p, dp = desired[0], desired[1]
    candidates, fits = {}, {}
    for which in STATE_SAMPLES:
        eta, _ = _state_at(log, which)
        e = pose_error(p, eta)
        w = jacobian_apply(eta[:, 3], target, 0.0, 0.0)            # J(psi) mu_c: world frame
        gains, covs = zip(*[_kinematic_axis(e[:, i], w[:, i] - dp[:, i]) for i in range(4)])
        K1, K2 = np.array([g[0] for g in gains]), np.array([g[1] for g in gains])
        res = target - kinematic_command(eta, p, dp, K1, K2)
        stats = residual_stats(res, target, threshold)
        candidates[which] = _score(stats)
        fits[which] = (K1, K2, covs, stats, e)
    which = min(candidates, key=candidates.get)
    K1, K2, covs, stats, e = fits[which]
    se = np.array([std_errors(np.array([K1[i], K2[i]]), covs[i]) for i in range(4)])
    arg = np.array([_p99(K1[i] * e[:, i] / K2[i]) for i in range(4)])
    ident_k2 = [bool(se[i, 1] <= REL_SE_MAX * K2[i] and arg[i] >= LINEAR_TANH)
                for i in range(4)]
    notes = _saturation_notes("K2", WORLD_AXES, ident_k2, arg, se[:, 1] / K2,
                              "|K1 e / K2|", lambda i: f"K1 = {K1[i]:.4g} (the slope)")
    return {"fitted_against": against, "state_sample": which,
            "state_sample_scores": candidates,
            "K1": K1.tolist(), "K2": K2.tolist(),
            "stderr": {"K1": se[:, 0].tolist(), "K2": se[:, 1].tolist()},
            "identifiable": {"K1": [bool(se[i, 0] <= REL_SE_MAX * K1[i]) for i in range(4)],
                             "K2": ident_k2},
            "tanh_argument_p99": arg.tolist(), "notes": notes,
            "residual": stats["axes"], "worst_axis": stats["worst_axis"],
            "worst_p99_ratio": stats["worst_p99_ratio"], "recovered": stats["recovered"]}


# -- eq. 29-30 ----------------------------------------------------------------------------
def backward_rate(mu_c: np.ndarray, period_s: float) -> np.ndarray:
    """(mu_c_k - mu_c_{k-1}) / T per sample, 0 at the first (as the flight code did)."""
    out = np.zeros_like(mu_c)
    out[1:] = (mu_c[1:] - mu_c[:-1]) / period_s                  # backward difference
    return out


def compensation(mu, mu_c, dmu_c, K3, K4, M, C, damping: str) -> np.ndarray:
    """Eq. 29-30 per axis with diagonal gains and model (numpy, samples x 4)."""
    d = mu if damping == "measured" else mu_c
    return M * (dmu_c + K4 * np.tanh(K3 * (mu_c - mu) / K4)) + C * d         # eq. 29-30


def _compensation_axis(mu, mu_c, dmu, d, y):
    """(M, C, K3, K4) and the covariance of their logs for one axis, robustly."""
    e = mu_c - mu
    floor = 1e-9 + 1e-6 * float(np.sqrt(np.mean(y ** 2)))

    def fun(th):
        m, c, k3, k4 = np.exp(th)
        return m * (dmu + k4 * np.tanh(k3 * e / k4)) + c * d - y               # eq. 29-30

    A = np.column_stack([dmu, e, d])                 # linear regime: M, M K3, C
    coef = trimmed_lstsq(A, y)
    m0 = coef[0] if coef[0] > 0 else 0.3
    k30 = coef[1] / m0 if coef[1] > 0 else 1.0
    c0 = coef[2] if coef[2] > 0 else 1.0
    top = max(_p99(k30 * e), 1e-6)
    starts = [np.log([m0, c0, k30, f * top]) for f in (0.5, 2.0, 20.0)]
    theta, scale = robust_fit(fun, starts, floor)
    return np.exp(theta), robust_stderr(fun, theta, scale)


def _compensation_summary(params, covs, e, stats) -> dict:
    """Gains, model, standard errors and identifiability of eq. 29-30 per axis; ``params[j]``
    and ``covs[j]`` in the order (M, C, K3, K4) (the covariance of their logs)."""
    M, C, K3, K4 = (np.array([p[i] for p in params]) for i in range(4))
    se = np.array([std_errors(params[j], covs[j]) for j in range(4)])  # axis x (M, C, K3, K4)
    mk3_se = [abs(M[j] * K3[j]) * float(np.sqrt(max(covs[j][0, 0] + covs[j][2, 2]
                                                    + 2 * covs[j][0, 2], 0.0)))
              for j in range(4)]
    arg = np.array([_p99(K3[j] * e[:, j] / K4[j]) for j in range(4)])
    ident = {k: [bool(se[j, i] <= REL_SE_MAX * v[j]) for j in range(4)]
             for i, (k, v) in enumerate((("M", M), ("C", C), ("K3", K3), ("K4", K4)))}
    ident["K4"] = [bool(ident["K4"][j] and arg[j] >= LINEAR_TANH) for j in range(4)]
    notes = _saturation_notes("K4", BODY_AXES, ident["K4"], arg, se[:, 3] / K4,
                              "|K3 (mu_c - mu) / K4|",
                              lambda j: f"M K3 = {M[j] * K3[j]:.4g} +- {mk3_se[j]:.2g}")
    return {"M": M.tolist(), "C": C.tolist(), "K3": K3.tolist(), "K4": K4.tolist(),
            "M_K3": (M * K3).tolist(),
            "stderr": {"M": se[:, 0].tolist(), "C": se[:, 1].tolist(), "K3": se[:, 2].tolist(),
                       "K4": se[:, 3].tolist(), "M_K3": mk3_se},
            "identifiable": ident, "tanh_argument_p99": arg.tolist(), "notes": notes,
            "residual": stats["axes"], "worst_axis": stats["worst_axis"],
            "worst_p99_ratio": stats["worst_p99_ratio"], "recovered": stats["recovered"]}


def fit_compensation(log: FlightLog, mu_c: np.ndarray, kin: dict, desired, period_s: float,
                     threshold: float) -> dict:
    """Eq. 29-30 fitted per axis to the logged mu_ref for each (damping, derivative); the
    structure with the lowest mean p99 ratio (:func:`_score`) is kept, all are reported with
    the runner-up's score beside the winner's."""
    eta, mu = _state_at(log, kin["state_sample"])
    p, dp, ddp = desired[:3]
    rates = {"backward_difference": backward_rate(mu_c, period_s),
             "exact": kinematic_law_rate(eta, mu, p, dp, ddp, kin["K1"], kin["K2"])[1]}
    y = log.mu_ref
    table, fits = {}, {}
    for damping in DAMPING:
        d = mu if damping == "measured" else mu_c
        for deriv in DERIVATIVES:
            dmu = rates[deriv]
            params, covs = zip(*[_compensation_axis(mu[:, j], mu_c[:, j], dmu[:, j], d[:, j],
                                                    y[:, j]) for j in range(4)])
            M, C, K3, K4 = (np.array([q[i] for q in params]) for i in range(4))
            res = y - compensation(mu, mu_c, dmu, K3, K4, M, C, damping)
            stats = residual_stats(res, y, threshold)
            name = f"{damping}/{deriv}"
            table[name] = {"score_mean_p99_ratio": _score(stats),
                           "p99_ratio": [stats["axes"][a]["p99_ratio"] for a in BODY_AXES]}
            fits[name] = (damping, deriv, params, covs, stats)
    best = min(table, key=lambda k: table[k]["score_mean_p99_ratio"])
    damping, deriv, params, covs, stats = fits[best]
    out = {"fitted_against": "mu_ref", "damping": damping, "command_derivative": deriv,
           "structures": table, **_ranking(table, best)}
    out.update(_compensation_summary(params, covs, mu_c - mu, stats))
    out["notes"] = out["notes"] + out.pop("ranking_notes")
    return out


def _ranking(table: dict, best: str) -> dict:
    """The runner-up structure and how clearly the winner beats it (score ratio; below 1/2 the
    structure counts as distinguished)."""
    others = sorted((v["score_mean_p99_ratio"], k) for k, v in table.items() if k != best)
    score, name = others[0]
    ratio = table[best]["score_mean_p99_ratio"] / score if score > 0 else 1.0
    notes = [] if ratio < 0.5 else [
        f"structure {best} is not clearly distinguished from {name} (scores "
        f"{table[best]['score_mean_p99_ratio']:.3g} and {score:.3g}): in the linear regime of "
        "tanh, C mu and C mu_c differ by C (mu_c - mu), which M K3 absorbs"]
    return {"runner_up": {"structure": name, "score_mean_p99_ratio": score,
                          "score_ratio": float(ratio)},
            "structure_distinguished": bool(ratio < 0.5), "ranking_notes": notes}


# -- without the kinematic command: everything against mu_ref ----------------------------
def _joint_model(theta, eta, mu, p, dp, ddp, period_s, damping, deriv):
    K1, K2, K3, K4, M, C = np.exp(theta).reshape(6, 4)
    if deriv == "exact":
        mu_c, dmu = kinematic_law_rate(eta, mu, p, dp, ddp, K1, K2)
    else:
        mu_c = kinematic_command(eta, p, dp, K1, K2)
        dmu = backward_rate(mu_c, period_s)
    return compensation(mu, mu_c, dmu, K3, K4, M, C, damping), mu_c


def fit_joint(log: FlightLog, desired, period_s: float, threshold: float,
              start: dict) -> tuple[dict, dict]:
    """K1 .. K4, M, C at once against mu_ref (no logged mu_c), for each structure and state
    sample; ``start`` holds the eq. 25 gains fitted to mu_ref as the first guess."""
    p, dp, ddp = desired[:3]
    y = log.mu_ref
    floor = 1e-9 + 1e-6 * float(np.sqrt(np.mean(y ** 2)))
    best = None
    table = {}
    for which in STATE_SAMPLES:
        eta, mu = _state_at(log, which)
        for damping in DAMPING:
            for deriv in DERIVATIVES:
                def fun(th, eta=eta, mu=mu, damping=damping, deriv=deriv):
                    return (_joint_model(th, eta, mu, p, dp, ddp, period_s, damping,
                                         deriv)[0] - y).ravel()
                K1, K2 = np.asarray(start["K1"]), np.asarray(start["K2"])
                mu_c0 = kinematic_command(eta, p, dp, K1, K2)
                dmu0 = (backward_rate(mu_c0, period_s) if deriv != "exact" else
                        kinematic_law_rate(eta, mu, p, dp, ddp, K1, K2)[1])
                d0 = mu if damping == "measured" else mu_c0
                init = [_compensation_axis(mu[:, j], mu_c0[:, j], dmu0[:, j], d0[:, j],
                                           y[:, j])[0] for j in range(4)]
                M0, C0, K30, K40 = (np.array([q[i] for q in init]) for i in range(4))
                x0 = np.log(np.concatenate([K1, K2, K30, K40, M0, C0]))
                theta, scale = robust_fit(fun, [x0], floor, max_nfev=JOINT_NFEV)
                u, mu_c = _joint_model(theta, eta, mu, p, dp, ddp, period_s, damping, deriv)
                stats = residual_stats(y - u, y, threshold)
                name = f"{which}:{damping}/{deriv}"
                table[name] = {"score_mean_p99_ratio": _score(stats),
                               "p99_ratio": [stats["axes"][a]["p99_ratio"] for a in BODY_AXES]}
                if best is None or table[name]["score_mean_p99_ratio"] < best[0]:
                    best = (table[name]["score_mean_p99_ratio"], which, damping, deriv,
                            theta, scale, fun, stats, mu_c - mu, eta, p)
    _, which, damping, deriv, theta, scale, fun, stats, e_mu, eta, p = best
    cov = robust_stderr(fun, theta, scale)
    vals = np.exp(theta)
    se = std_errors(vals, cov).reshape(6, 4)
    K1, K2, K3, K4, M, C = vals.reshape(6, 4)
    e = pose_error(p, eta)
    arg = np.array([_p99(K1[i] * e[:, i] / K2[i]) for i in range(4)])
    ident_k2 = [bool(se[1, i] <= REL_SE_MAX * K2[i] and arg[i] >= LINEAR_TANH)
                for i in range(4)]
    kin = {"fitted_against": "mu_ref (the kinematic command is not logged: only mu_ref can be "
                             "fitted; K1, K2 are identified through the compensation)",
           "state_sample": which, "K1": K1.tolist(), "K2": K2.tolist(),
           "stderr": {"K1": se[0].tolist(), "K2": se[1].tolist()},
           "identifiable": {"K1": [bool(se[0, i] <= REL_SE_MAX * K1[i]) for i in range(4)],
                            "K2": ident_k2},
           "tanh_argument_p99": arg.tolist(),
           "notes": _saturation_notes("K2", WORLD_AXES, ident_k2, arg, se[1] / K2,
                                      "|K1 e / K2|", lambda i: f"K1 = {K1[i]:.4g} (the slope)"),
           "residual": None, "worst_axis": stats["worst_axis"],
           "worst_p99_ratio": stats["worst_p99_ratio"], "recovered": stats["recovered"]}
    covs = [cov[np.ix_([16 + j, 20 + j, 8 + j, 12 + j], [16 + j, 20 + j, 8 + j, 12 + j])]
            for j in range(4)]
    params = [np.array([M[j], C[j], K3[j], K4[j]]) for j in range(4)]
    comp = {"fitted_against": "mu_ref", "damping": damping, "command_derivative": deriv,
            "state_sample": which, "structures": table,
            **_ranking(table, f"{which}:{damping}/{deriv}")}
    comp.update(_compensation_summary(params, covs, e_mu, stats))
    comp["notes"] = comp["notes"] + comp.pop("ranking_notes")
    return kin, comp


# -- the whole recovery -------------------------------------------------------------------
def recover_law(log: FlightLog, period_s: float, threshold: float = THRESHOLD) -> dict:
    """The tracking law a closed-loop log flew: eq. 25 and eq. 29-30, fitted and judged.

    Parameters
    ----------
    log : FlightLog
        A tracking flight with its desired trajectory (``desired``); ``mu_c`` (the kinematic
        command) and ``desired_rate`` are used when the log carries them.
    period_s : float
        The flight code's control period T [s], the step of the backward difference.
    threshold : float
        The recovery rule's fraction (see the module): p99 |residual| <= threshold p99
        |logged| on every axis.

    Returns
    -------
    dict
        ``law`` (``dynamic_compensation`` or ``kinematic``), ``kinematic`` and ``compensation``
        (gains, model, structure, standard errors, identifiability, residuals per axis,
        ``recovered``), ``recovered`` (both stages), ``rule``, ``threshold``, ``period_s``,
        ``desired_rate`` (how eta_d_dot was obtained). Plain floats and lists (YAML-ready).

    Raises
    ------
    LogError
        The log has no desired trajectory.
    """
    desired = desired_signals(log)
    head = {"source": log.source, "samples": int(log.n), "period_s": float(period_s),
            "threshold": float(threshold), "rule": RULE.format(pct=100 * threshold),
            "desired_rate": desired[3]}
    y = log.mu_ref
    if log.mu_c is not None:
        kin = fit_kinematic(log, log.mu_c, desired, threshold, "mu_c (logged kinematic command)")
        same = residual_stats(y - log.mu_c, y, threshold)
        if same["recovered"]:
            comp = {"fitted_against": "mu_ref", "skipped": "mu_ref equals the logged mu_c "
                    "within the rule: a pure kinematic law was flown, no compensation",
                    "residual": same["axes"], "worst_axis": same["worst_axis"],
                    "worst_p99_ratio": same["worst_p99_ratio"], "recovered": True}
            return {**head, "law": "kinematic", "kinematic": kin, "compensation": comp,
                    "recovered": kin["recovered"]}
        comp = fit_compensation(log, log.mu_c, kin, desired, period_s, threshold)
    else:
        pure = fit_kinematic(log, y, desired, threshold, "mu_ref (no kinematic command logged)")
        if pure["recovered"]:
            comp = {"fitted_against": "mu_ref", "skipped": "mu_ref follows eq. 25 alone within "
                    "the rule: a pure kinematic law was flown, no compensation",
                    "recovered": True}
            return {**head, "law": "kinematic", "kinematic": pure, "compensation": comp,
                    "recovered": True}
        kin, comp = fit_joint(log, desired, period_s, threshold, pure)
    return {**head, "law": "dynamic_compensation", "kinematic": kin, "compensation": comp,
            "recovered": bool(kin["recovered"] and comp["recovered"])}


def summary(result: dict) -> list[str]:
    """The result as text lines: the law, each stage's gains and per-axis residuals, the rule."""
    k, c = result["kinematic"], result["compensation"]
    f = lambda v: "[" + ", ".join(f"{x:.4g}" for x in v) + "]"           # noqa: E731
    lines = [f"{result['source']}: {result['law']} law, "
             f"{'recovered' if result['recovered'] else 'NOT recovered'} "
             f"({result['samples']} samples, period {result['period_s']:.6g} s; desired rate "
             f"{result['desired_rate']})",
             f"rule: {result['rule']}",
             f"kinematic (eq. 25, state of sample {k['state_sample']}, against "
             f"{k['fitted_against']}): K1 = {f(k['K1'])}, K2 = {f(k['K2'])}"]
    for name, part in (("kinematic", k), ("compensation", c)):
        if name == "compensation":
            if "skipped" in c:
                lines.append(f"compensation: {c['skipped']}")
            else:
                lines.append(f"compensation (eq. 29-30, damping {c['damping']}, mu_c_dot "
                             f"{c['command_derivative']}): K3 = {f(c['K3'])}, K4 = "
                             f"{f(c['K4'])}, M = {f(c['M'])}, C = {f(c['C'])}")
        res = part.get("residual")
        if res:
            lines.append(f"  {'axis':6s} {'rms':>10s} {'p99':>10s} {'max':>10s} "
                         f"{'rms/rms':>9s} {'p99/p99':>9s}")
            for a, r in res.items():
                lines.append(f"  {a:6s} {r['rms']:10.3g} {r['p99']:10.3g} {r['max']:10.3g} "
                             f"{r['rms_relative']:9.3g} {r['p99_ratio']:9.3g}"
                             f"{'' if r['passed'] else '  above the threshold'}")
        lines += [f"  note: {n}" for n in part.get("notes", [])]
        lines.append(f"  {name}: {'recovered' if part['recovered'] else 'NOT recovered'} "
                     f"(worst axis {part['worst_axis']}: p99 ratio "
                     f"{part['worst_p99_ratio']:.3g})" if "worst_axis" in part else
                     f"  {name}: {'recovered' if part['recovered'] else 'NOT recovered'}")
    return lines
