"""Identification of the velocity-input model: filtered least squares, delay search, output error.

Steps, each on all training logs pooled:

1. per-axis input delay (``delay: auto``): for every candidate delay on a grid, fit the axis by
   filtered least squares and simulate it free-running; keep the delay with the least free-run
   error (the regression residual would favour no delay, the simulation does not);
2. filtered least squares pi = Phi^+ Omega with the chosen delays (``regressor.py``), leaving out
   and reporting what the data cannot identify (``lsq.py``);
3. output-error refinement (``refine: output_error``): minimise the free-run simulation error
   over the parameters (and, for the diagonal structure, the delays as continuous values) with
   ``scipy.optimize.least_squares``, started from the least-squares estimate;
4. standard errors by Newey-West from the final residuals (the residuals of a free run are
   strongly autocorrelated; the i.i.d. formula would understate them by an order of magnitude).
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ..errors import LogError
from ..logs.flightlog import DataWarning, FlightLog
from ..models.velocity import AXES, DIAGONAL_PAIRS, PARAM_NAMES, VelocityModel, param_index
from .filters import filter_zoh
from .freerun import free_run, simulate_axis
from .lsq import fit_row, newey_west_covariance
from .regressor import ROW_PARAMS, filtered_commands, regressors

DELAY_STEP_S = 0.02                                      # grid of candidate delays [s]
DELAY_MAX_S = 2.0                                        # default upper search bound [s]
DELAY_AT_BOUND_S = 1e-3                                  # an estimate this close is "at" it
EXCITATION_MIN = 1e-3                                    # std of a command that moved at all


@dataclass
class IdentifyOptions:
    structure: str = "diagonal"
    filter_lambda: float = 1.0
    delay: str | dict = "auto"           # "auto" | "none" | {axis: seconds}
    refine: str = "output_error"
    dx: float = 0.0
    dy: float = 0.0
    delay_max_s: float = DELAY_MAX_S
    estimator: str = "least_squares"     # least_squares | instrumental (instrumental.py)

    def delay_grid(self) -> np.ndarray:
        return np.round(np.arange(0.0, self.delay_max_s + 1e-9, DELAY_STEP_S), 6)


@dataclass
class IdentifyResult:
    model: VelocityModel
    stderr: dict                        # parameter name -> standard error (estimated ones)
    stderr_delay: dict
    estimated: list[str]
    identifiability: dict
    ls_params: np.ndarray               # before refinement
    warnings: list[str] = field(default_factory=list)


def _row_names(structure: str, row: int) -> list[str]:
    if structure == "diagonal":
        return list(DIAGONAL_PAIRS[row])
    return [f"p{n}" for n in ROW_PARAMS[row]]


def least_squares_fit(logs: list[FlightLog], opts: IdentifyOptions, delay: np.ndarray,
                      rows=range(4)):
    """Filtered least squares of the rows ``rows`` of eq. 20; returns RowFit per row."""
    phis = [regressors(log, opts.filter_lambda, opts.dx, opts.dy, opts.structure) for log in logs]
    omegas = [filtered_commands(log, opts.filter_lambda, delay) for log in logs]
    segments = [log.n for log in logs]
    fits = {}
    for i in rows:
        Phi = np.vstack([p[i] for p in phis])
        y = np.concatenate([o[:, i] for o in omegas])
        groups = [("p16", "p17")] if i == 3 and opts.structure == "full" else []
        fits[i] = fit_row(Phi, y, _row_names(opts.structure, i), segments, groups)
    return fits


def _axis_residuals(logs, axis, m, c, tau):
    if m <= 0 or c <= 0:
        return np.concatenate([np.full(log.n, 1e3) for log in logs])
    return np.concatenate([simulate_axis(log, axis, m, c, tau) - log.mu[:, axis] for log in logs])


def search_delays(logs: list[FlightLog], opts: IdentifyOptions) -> np.ndarray:
    """Per-axis delay with the least free-run error of the least-squares fit (step 1)."""
    diag = IdentifyOptions(structure="diagonal", filter_lambda=opts.filter_lambda)
    phis = [regressors(log, opts.filter_lambda, 0.0, 0.0, "diagonal") for log in logs]
    best = np.zeros(4)
    grid = opts.delay_grid()
    for i in range(4):
        Phi = np.vstack([p[i] for p in phis])
        errs = []
        for tau in grid:
            y = np.concatenate([filter_zoh(log.t, log.mu_ref[:, i], diag.filter_lambda, delay=tau)
                                for log in logs])
            m, c = np.linalg.lstsq(Phi, y, rcond=None)[0]
            errs.append(np.sum(_axis_residuals(logs, i, m, c, tau) ** 2))
        best[i] = grid[int(np.argmin(errs))]
    return best


def delay_bound_warnings(delay, delay_max_s: float) -> list[str]:
    """One DataWarning per axis whose delay estimate ends at a bound of the search."""
    out = []
    for a, d in zip(AXES, delay):
        if d >= delay_max_s - DELAY_AT_BOUND_S:
            msg = (f"axis {a}: the delay estimate {d:.3f} s ends at the upper search bound "
                   f"delay_max_s = {delay_max_s:g} s; the true delay may be longer (raise "
                   "identify.delay_max_s)")
        elif d <= DELAY_AT_BOUND_S:
            msg = (f"axis {a}: the delay estimate {d:.3f} s ends at the lower search bound 0 s "
                   "(no dead time found; the lag may absorb it)")
        else:
            continue
        warnings.warn(msg, DataWarning, stacklevel=3)
        out.append(msg)
    return out


def _check_excitation(logs: list[FlightLog]) -> list[str]:
    cmds = np.vstack([log.mu_ref for log in logs])
    out = []
    for i, a in enumerate(AXES):
        if np.std(cmds[:, i]) < EXCITATION_MIN:
            msg = (f"axis {a}: its command {a}_ref never moved in the training logs "
                   f"(std {np.std(cmds[:, i]):.2g}); its parameters are not identifiable from them")
            warnings.warn(msg, DataWarning, stacklevel=3)
            out.append(msg)
    return out


def identify(logs: list[FlightLog], opts: IdentifyOptions) -> IdentifyResult:
    """Identify the velocity-input model from the training ``logs`` (all pooled)."""
    if not logs:
        raise LogError("identify: no training logs")
    warn = _check_excitation(logs)
    if opts.estimator == "instrumental":
        delay = None                       # searched by the IV criterion (eq. I4)
    elif opts.delay == "auto":
        delay = search_delays(logs, opts)
    elif opts.delay == "none":
        delay = np.zeros(4)
    else:
        delay = np.array([float(opts.delay[a]) for a in AXES])

    if opts.estimator == "instrumental":
        return _identify_instrumental(logs, opts, warn)
    if opts.structure == "second_order":
        return _identify_second_order(logs, opts, warn)
    fits = least_squares_fit(logs, opts, delay)
    params = np.zeros(18)
    stderr = np.full(18, np.nan)
    notes, conds = [], {}
    for i, fit in fits.items():
        conds[AXES[i]] = fit.condition
        notes += fit.notes
        for name, v, s, e in zip(fit.names, fit.estimate, fit.stderr, fit.estimated):
            if e:
                params[int(name[1:]) - 1], stderr[int(name[1:]) - 1] = v, s
    estimated = [n for i, n in enumerate(PARAM_NAMES) if np.isfinite(stderr[i])]
    ls_params = params.copy()
    stderr_delay = {a: None for a in AXES}

    coupled = opts.structure == "full" and (opts.dx != 0 or opts.dy != 0)
    if opts.refine == "output_error" and not coupled:
        for i, (a, b) in enumerate((param_index(m), param_index(c)) for m, c in DIAGONAL_PAIRS):
            if not (params[a] > 0 and params[b] > 0):
                continue
            free_delay = opts.delay == "auto"
            x0 = [params[a], params[b]] + ([delay[i]] if free_delay else [])
            lo = [1e-6, 1e-6] + ([0.0] if free_delay else [])
            hi = [np.inf, np.inf] + ([opts.delay_max_s] if free_delay else [])
            fun = (lambda th, i=i: _axis_residuals(logs, i, th[0], th[1], th[2])) if free_delay \
                else (lambda th, i=i: _axis_residuals(logs, i, th[0], th[1], delay[i]))
            res = least_squares(fun, np.clip(x0, lo, np.minimum(hi, 1e6)), bounds=(lo, hi),
                                x_scale="jac", diff_step=1e-4)
            params[a], params[b] = res.x[:2]
            cov = newey_west_covariance(res.jac, res.fun, segments=[log.n for log in logs])
            stderr[a], stderr[b] = np.sqrt(np.diag(cov))[:2]
            if free_delay:
                delay[i] = res.x[2]
                stderr_delay[AXES[i]] = float(np.sqrt(cov[2, 2]))
    elif opts.refine == "output_error":
        params, stderr = _refine_coupled(logs, params, stderr, delay, opts, estimated)

    model = VelocityModel(params, delay, opts.dx, opts.dy, structure=opts.structure)
    if opts.delay == "auto":
        warn += delay_bound_warnings(delay, opts.delay_max_s)
    ident = {"structure": opts.structure, "estimated": estimated,
             "not_estimated": [n for n in PARAM_NAMES if n not in estimated],
             "scaled_condition_number": conds, "notes": notes,
             "max_identifiable": 8 if (opts.structure == "diagonal"
                                       or (opts.dx == 0 and opts.dy == 0)) else 17}
    return IdentifyResult(model, {n: float(stderr[i]) for i, n in enumerate(PARAM_NAMES)
                                  if n in estimated},
                          stderr_delay, estimated, ident, ls_params, warn)


def _refine_coupled(logs, params, stderr, delay, opts, estimated):
    """Output error over all estimated parameters of the coupled (offset) model, delays fixed."""
    idx = [int(n[1:]) - 1 for n in estimated]
    base = params.copy()

    def residuals(theta):
        p = base.copy()
        p[idx] = theta
        model = VelocityModel(p, delay, opts.dx, opts.dy, structure="full")
        try:
            with np.errstate(all="ignore"):
                r = np.concatenate([(free_run(model, log) - log.mu).ravel() for log in logs])
        except np.linalg.LinAlgError:
            r = np.full(sum(log.n for log in logs) * 4, 1e3)
        return np.where(np.isfinite(r), r, 1e3)

    res = least_squares(residuals, base[idx], x_scale="jac", diff_step=1e-4, max_nfev=60)
    params = base.copy()
    params[idx] = res.x
    cov = newey_west_covariance(res.jac, res.fun)
    stderr = stderr.copy()
    stderr[idx] = np.sqrt(np.diag(cov))
    return params, stderr


def hold_out(logs: list[FlightLog], fraction: float) -> tuple[list[FlightLog], list[FlightLog]]:
    """Split each log into a training head and a validation tail of ``fraction``."""
    train, val = [], []
    for log in logs:
        cut = int(round(log.n * (1.0 - fraction)))
        train.append(log.slice(0, cut, suffix=f"[0:{cut}]"))
        val.append(log.slice(cut, None, suffix=f"[{cut}:]"))
    return train, val


def _identify_second_order(logs, opts: IdentifyOptions, warn: list[str]) -> IdentifyResult:
    """Structure second_order (eq. S1 per axis): the paper's fit first, then each axis."""
    from .second_order import fit_axis
    if opts.dx != 0 or opts.dy != 0:
        raise LogError("identify.structure: second_order is fitted per axis and needs the point "
                       "of interest at the centre of mass (vehicle.dx = vehicle.dy = 0)")
    first = identify(logs, IdentifyOptions("diagonal", opts.filter_lambda, opts.delay,
                                           "output_error", delay_max_s=opts.delay_max_s))
    p1 = first.model.params
    params, stderr = np.zeros(18), {}
    j2, delay, stderr_delay, stderr_j2, ls = np.zeros(4), np.zeros(4), {}, {}, np.zeros(18)
    fixed = None if opts.delay == "auto" else \
        (np.zeros(4) if opts.delay == "none" else np.array([float(opts.delay[a]) for a in AXES]))
    for i, (a, b) in enumerate(((0, 8), (2, 10), (4, 12), (7, 17))):
        f = fit_axis(logs, i, opts.filter_lambda, (p1[a], p1[b]), opts.delay_grid(),
                     delay=None if fixed is None else fixed[i],
                     refine=opts.refine == "output_error", delay_max_s=opts.delay_max_s)
        params[a], params[b], j2[i], delay[i] = f["m"], f["c"], f["j"], f["tau"]
        ls[a], ls[b] = f["ls"][1], f["ls"][2]
        stderr[f"p{a + 1}"], stderr[f"p{b + 1}"] = f["stderr"]["m"], f["stderr"]["c"]
        stderr_j2[AXES[i]], stderr_delay[AXES[i]] = f["stderr"]["j"], f["stderr"]["tau"]
    if opts.delay == "auto":
        warn += delay_bound_warnings(delay, opts.delay_max_s)
    model = VelocityModel(params, delay, structure="second_order", j2=j2)
    estimated = [n for n in PARAM_NAMES if n in stderr]
    ident = dict(first.identifiability, structure="second_order", estimated=estimated,
                 not_estimated=[n for n in PARAM_NAMES if n not in estimated],
                 stderr_J2=stderr_j2, J2_least_squares=[0.0] * 4)
    return IdentifyResult(model, stderr, stderr_delay, estimated, ident, ls, warn)


def _identify_instrumental(logs, opts: IdentifyOptions, warn: list[str]) -> IdentifyResult:
    """estimator: instrumental (diagonal structure), eqs. I1-I4 of instrumental.py."""
    from .instrumental import WEAK_R2, first_stage
    from .instrumental import fit_axis as iv_fit_axis
    if opts.structure != "diagonal" or opts.dx != 0 or opts.dy != 0:
        raise LogError("identify.estimator: instrumental fits the diagonal structure with the "
                       "point of interest at the centre of mass (structure: diagonal, "
                       "vehicle.dx = vehicle.dy = 0)")
    staged = [first_stage(log) for log in logs]
    hats = [s[0] for s in staged]
    r2 = np.min([s[1] for s in staged], axis=0)
    fixed = None if opts.delay == "auto" else \
        (np.zeros(4) if opts.delay == "none" else np.array([float(opts.delay[a]) for a in AXES]))
    phis = [regressors(log, opts.filter_lambda, 0.0, 0.0, "diagonal") for log in logs]
    params, stderr = np.zeros(18), np.full(18, np.nan)
    ls_params, delay = np.zeros(18), np.zeros(4)
    stderr_delay: dict = {a: None for a in AXES}
    iv_first, fallback, plain = {}, [], None
    for i, (pm, pc) in enumerate(DIAGONAL_PAIRS):
        a, b = param_index(pm), param_index(pc)
        if r2[i] < WEAK_R2:
            msg = (f"axis {AXES[i]}: the desired trajectory explains {r2[i]:.0%} of its command "
                   f"(first-stage R^2 below {WEAK_R2:.0%}; e.g. a constant desired yaw): no "
                   "instrument for it, so it keeps the least-squares estimate, which feedback "
                   "biases")
            warnings.warn(msg, DataWarning, stacklevel=3)
            warn.append(msg)
            if plain is None:
                plain = identify(logs, dataclasses.replace(opts, estimator="least_squares"))
            params[[a, b]] = plain.model.params[[a, b]]
            ls_params[[a, b]] = plain.ls_params[[a, b]]
            delay[i] = plain.model.delay_s[i]
            stderr[a], stderr[b] = plain.stderr[pm], plain.stderr[pc]
            stderr_delay[AXES[i]] = plain.stderr_delay[AXES[i]]
            fallback.append(AXES[i])
            continue
        Phi = np.vstack([p[i] for p in phis])

        def theta_ls(tau, i=i, Phi=Phi):
            y = np.concatenate([filter_zoh(g.t, g.mu_ref[:, i], opts.filter_lambda, delay=tau)
                                for g in logs])
            return np.linalg.lstsq(Phi, y, rcond=None)[0]

        f = iv_fit_axis(logs, hats, i, opts.filter_lambda, opts.delay_grid(), theta_ls,
                        delay=None if fixed is None else fixed[i],
                        refine=opts.refine == "output_error", delay_max_s=opts.delay_max_s)
        params[a], params[b], delay[i] = f["m"], f["c"], f["tau"]
        ls_params[a], ls_params[b] = theta_ls(f["tau"])
        iv_first[AXES[i]] = f["iv"]
        if f["result"] is not None:
            res = f["result"]
            cov = newey_west_covariance(res.jac, res.fun, segments=[g.n for g in logs])
            stderr[a], stderr[b] = np.sqrt(np.abs(np.diag(cov)))[:2]
            if fixed is None:
                stderr_delay[AXES[i]] = float(np.sqrt(abs(cov[2, 2])))
        else:
            from .instrumental import iv_estimate
            _, cov = iv_estimate(logs, hats, i, opts.filter_lambda, f["tau"], f["iv"],
                                 covariance=True)
            stderr[a], stderr[b] = np.sqrt(np.abs(np.diag(cov)))
    model = VelocityModel(params, delay, structure="diagonal")
    if opts.delay == "auto":
        warn += delay_bound_warnings(delay, opts.delay_max_s)
    estimated = [n for i, n in enumerate(PARAM_NAMES) if np.isfinite(stderr[i])]
    ident = {"structure": "diagonal", "estimator": "instrumental", "estimated": estimated,
             "not_estimated": [n for n in PARAM_NAMES if n not in estimated],
             "first_stage_r2": {a: float(v) for a, v in zip(AXES, r2)},
             "iv_before_refinement": iv_first, "least_squares_axes": fallback,
             "notes": [], "max_identifiable": 8,
             "scaled_condition_number": {}}
    return IdentifyResult(model, {n: float(stderr[i]) for i, n in enumerate(PARAM_NAMES)
                                  if n in estimated},
                          stderr_delay, estimated, ident, ls_params, warn)
