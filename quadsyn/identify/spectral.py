"""Disturbance and sensing models fitted to residual spectra, with the spread between flights.

Two residuals of the open-loop flights carry what the model does not explain:

- the **free-run velocity residual** e = mu - mu_sim (the model driven by the logged commands
  alone), per body axis. Read as an input disturbance d through the axis' first-order lag
  G(s) = 1 / (m s + c) above white velocity-measurement noise (one-sided densities)::

      G_e(f) = |G(j 2 pi f)|^2 G_d(f) + G_n,  so  G_d = (G_e - G_n) ((2 pi f m)^2 + c^2)  (eq. S1)

  estimated per log-spaced band (``BANDS_PER_OCTAVE``) from the pooled periodogram: a density of
  any shape, the slow part (a drift over a minute) and the fast one alike, whatever the residual
  shows; G_n is the floor above ``NOISE_FLOOR_HZ``. A draw synthesizes d from G_d
  (:func:`synthesize`);
- the **position-against-velocity residual** b = p - (p_0 + int J(psi) mu dt), per world axis
  (x, y, z, psi): what the position estimate says beyond the integrated velocity. A GNSS or
  vision estimate has white noise n (std s_p) and a slow drift whose rate r is a sum of
  Gauss-Markov processes (sigma_r, T_r); the sample increments db_k = b_{k+1} - b_k then have::

      S_db(w) = 2 s_p^2 (1 - cos w) + sum h^2 sigma_r^2 (1 - a^2) / |1 - a e^{-jw}|^2,
      a = e^{-h/T_r}                                                                       (eq. S2)

  fitted to the periodograms by the Whittle likelihood sum_k [log S(w_k) + I_k / S(w_k)]
  (Whittle 1953), the number of rate components (1 or 2) chosen by BIC.

One spectrum pooled over flights hides that flights differ (wind, battery, payload): each
process also carries ``flight_log_std``, the spread across the training flights of the log of
their power against the pooled model, and a simulated draw is a new flight whose log-intensity
is the predictive Student t of that sample (:func:`flight_z`).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import minimize

from ..logs.flightlog import FlightLog
from ..models.velocity import AXES, VelocityModel

POSE = ("x", "y", "z", "psi")
T_MIN_S, T_MAX_FACTOR = 0.05, 5.0                # correlation times: 50 ms .. 5 flight lengths
BANDS_PER_OCTAVE = 3
NOISE_FLOOR_HZ = 5.0   # above this the residual is taken as velocity-measurement noise
Z_CUT = 6.0           # a drawn flight's log-intensity is cut at this many spreads
SCALE_BAND_HZ = 1.0    # the flights' intensity spread is measured where a closed loop feels it
F_MAX_HZ = 1.0     # eq. S2 is fitted below this: above it the position and velocity estimates'
                   # relative timing (a sample of lag), not the drift, shapes the increments


def uniform(t: np.ndarray, x: np.ndarray, h: float) -> np.ndarray:
    """``x`` (N, ...) resampled to the uniform grid t[0] + k h by linear interpolation."""
    tu = np.arange(t[0], t[-1] + 1e-12, h)
    return np.column_stack([np.interp(tu, t, x[:, j]) for j in range(x.shape[1])])


def periodogram(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(w_k, I_k), k = 1 .. n/2: I = |sum x e^{-jwk}|^2 / n of the demeaned series (w in
    rad/sample)."""
    x = x - x.mean()
    n = x.shape[0]
    X = np.fft.rfft(x)
    k = np.arange(1, n // 2 + 1)
    return 2 * np.pi * k / n, np.abs(X[k]) ** 2 / n


def _whittle(spec, ws, Is, theta) -> float:
    total = 0.0
    for w, I in zip(ws, Is):
        S = spec(theta, w)
        if not np.all(np.isfinite(S)) or np.any(S <= 0):
            return 1e300
        total += float(np.sum(np.log(S) + I / S))
    return total


def _fit(spec, ws, Is, starts):
    best = None
    for x0 in starts:
        r = minimize(lambda th: _whittle(spec, ws, Is, th), x0, method="Nelder-Mead",
                     options={"xatol": 1e-6, "fatol": 1e-9, "maxiter": 4000, "maxfev": 8000})
        if best is None or r.fun < best.fun:
            best = r
    return best


# -- eq. S1: input disturbance + velocity noise from the free-run residual ------------------
def band_edges(f_min: float, f_max: float) -> np.ndarray:
    """Log-spaced band edges, ``BANDS_PER_OCTAVE`` a doubling, from f_min to f_max [Hz]."""
    n = max(1, int(np.ceil(BANDS_PER_OCTAVE * np.log2(f_max / f_min))))
    return f_min * (f_max / f_min) ** (np.arange(n + 1) / n)


def velocity_residuals(model: VelocityModel, logs: list[FlightLog], h: float) -> list:
    """Free-run residuals mu - mu_sim of every log, each resampled to step ``h`` (n_k, 4)."""
    from .freerun import free_run
    return [uniform(log.t, log.mu - free_run(model, log), h) for log in logs]


def flight_scale_log_std(ratios: list[np.ndarray]) -> float:
    """The spread between flights of the log power ratio measured / model (one mean ratio per
    flight over its bins): the flight-to-flight variation of the process' intensity that one
    stationary spectrum cannot show (sample std, n - 1 dof; 0 for a single flight)."""
    logs = np.log([max(float(np.mean(r)), 1e-12) for r in ratios if r.size])
    return float(np.std(logs, ddof=1)) if logs.shape[0] > 1 else 0.0


def band_means(f: np.ndarray, x: np.ndarray, edges: np.ndarray):
    """(band centres, mean of x per band) over the bands of ``edges`` that hold a frequency."""
    band = np.digitize(f, edges) - 1
    idx = [b for b in range(edges.shape[0] - 1) if np.any(band == b)]
    return (np.array([np.sqrt(edges[b] * edges[b + 1]) for b in idx]),
            np.array([x[band == b].mean() for b in idx]))


def inv_G2_at(f, m, c):
    """1 / |G(j 2 pi f)|^2 = (2 pi f m)^2 + c^2 of an axis m mu_dot + c mu = u."""
    return (2 * np.pi * np.asarray(f) * m) ** 2 + c ** 2


def fit_input_disturbance(model: VelocityModel, logs: list[FlightLog], h: float) -> dict:
    """Per axis: the input disturbance's one-sided density G_d(f) in log-spaced bands (eq. S1
    inverted), the white velocity-noise floor and the flights' intensity spread.

    With the pooled periodogram I_k of the residual (E I = S_e / h in rad/sample units, so the
    one-sided density is G_e = 2 h I), the noise floor G_n is the lowest band mean above
    ``NOISE_FLOOR_HZ`` and, per band, G_d = mean((G_e - G_n) / |G(j 2 pi f)|^2) (eq. S1 solved
    for S_d).
    """
    model = model.first_order()
    res = velocity_residuals(model, logs, h)
    edges = band_edges(1.0 / max(log.t[-1] - log.t[0] for log in logs), 0.5 / h)
    axes = {}
    for j, a in enumerate(AXES):
        m, c = model.M_diagonal[j], model.C_diagonal[j]
        pg = [periodogram(r[:, j]) for r in res]
        f = np.concatenate([w for w, _ in pg]) / (2 * np.pi * h)
        Ge = 2 * h * np.concatenate([i for _, i in pg])
        centre, means = band_means(f, Ge, edges)
        hi = centre >= NOISE_FLOOR_HZ
        Gn = float(means[hi].min()) if np.any(hi) else 0.0
        centre, Gd = band_means(f, np.maximum(Ge - Gn, 0.0) * inv_G2_at(f, m, c), edges)
        ratios = []
        for w, i in pg:                            # each flight against the pooled density
            fk = w[w <= 2 * np.pi * h * SCALE_BAND_HZ] / (2 * np.pi * h)
            model_Ge = density_at(centre, Gd, fk) / inv_G2_at(fk, m, c) + Gn
            ratios.append(2 * h * i[:fk.shape[0]] / model_Ge)
        axes[a] = {"frequency_hz": centre.tolist(), "density": Gd.tolist(),
                   "velocity_noise_std": float(np.sqrt(Gn / (2 * h))),
                   "flight_log_std": flight_scale_log_std(ratios)}
    return axes


def density_at(centre, density, f) -> np.ndarray:
    """A band density at frequencies ``f``: linear in log-log between band centres, held
    beyond the first and last (the lowest band stands for everything slower)."""
    lc = np.log(np.asarray(centre, float))
    ld = np.log(np.maximum(np.asarray(density, float), 1e-30))
    lf = np.log(np.clip(np.asarray(f, float), np.exp(lc[0]), np.exp(lc[-1])))
    return np.exp(np.interp(lf, lc, ld))


def synthesize(centre, density, n: int, h: float, rng: np.random.Generator) -> np.ndarray:
    """``n`` samples at step ``h`` of a stationary Gaussian process of one-sided density
    G(f) (spectral synthesis): X_k = W_k sqrt(G(f_k) / (2 h)), W = rfft(white), x = irfft(X).
    The record is generated twice as long and cut, so it carries no period of its own."""
    N = 2 * n
    W = np.fft.rfft(rng.standard_normal(N))
    f = np.fft.rfftfreq(N, h)
    G = density_at(centre, density, np.maximum(f, f[1]))
    G[0] = 0.0                                     # zero mean: the slowest band covers drift
    return np.fft.irfft(W * np.sqrt(G / (2 * h)), n=N)[:n]


def _tau(z: float, T_max: float) -> float:
    """A correlation time in (T_MIN_S, T_max) from an unbounded parameter."""
    return T_MIN_S + (T_max - T_MIN_S) * float(0.5 * (1.0 + np.tanh(0.5 * z)))  # logistic(z)


def _untau(T: float, T_max: float) -> float:
    f = np.clip((T - T_MIN_S) / (T_max - T_MIN_S), 1e-6, 1 - 1e-6)
    return float(np.log(f / (1 - f)))


# -- eq. S2: position noise and drift from position against integrated velocity -------------
LAG_GRID_S = np.arange(-0.1, 0.1001, 0.005)    # relative timing of position and velocity
LAG_GAIN = 0.05    # a lag is kept when it removes at least this share of the increments' power


def position_residuals(logs: list[FlightLog], h: float) -> tuple[list, np.ndarray]:
    """b = p - (p_0 + int J(psi) mu(t - delta) dt) per world axis (x, y, z, psi), resampled
    to ``h``, and the lags delta (logs x 4) that make the increments of b smallest: the two
    estimates' relative timing, which is not drift."""
    out, lags = [], []
    for log in logs:
        psi = log.eta[:, 3]
        c, s = np.cos(psi), np.sin(psi)
        mu = log.mu
        v = np.column_stack([c * mu[:, 0] - s * mu[:, 1], s * mu[:, 0] + c * mu[:, 1],
                             mu[:, 2], mu[:, 3]])
        cols, best = [], []
        for j in range(4):
            cands = []
            for d in LAG_GRID_S:
                vj = np.interp(log.t - d, log.t, v[:, j])
                b = log.eta[:, j] - (log.eta[0, j] + cumulative_trapezoid(vj, log.t,
                                                                          initial=0.0))
                cands.append((float(np.sum(np.diff(b) ** 2)), float(d), b))
            zero = next(c for c in cands if abs(c[1]) < 1e-12)
            best_c = min(cands, key=lambda c: c[0])
            # a lag only where it clearly explains the increments (not noise-level gains)
            _, d, b = best_c if best_c[0] < (1 - LAG_GAIN) * zero[0] else zero
            cols.append(b)
            best.append(d)
        out.append(uniform(log.t, np.column_stack(cols), h))
        lags.append(best)
    return out, np.array(lags)


def _s2(h: float, T_max: float, K: int):
    def spec(th, w):
        S = 2 * np.exp(2 * th[0]) * (1 - np.cos(w))                             # eq. S2
        for i in range(K):
            sr, T = np.exp(th[1 + 2 * i]), _tau(th[2 + 2 * i], T_max)
            a = np.exp(-h / T)
            S = S + h ** 2 * sr ** 2 * (1 - a * a) / np.abs(1 - a * np.exp(-1j * w)) ** 2
        return S
    return spec


def _s2_fit(ws, Is, h, T_max, K, guesses, white=None):
    """Whittle fit of eq. S2 with K rate components (white std fixed when given)."""
    spec = _s2(h, T_max, K)
    if white is not None:
        lw = np.log(white)
        full = lambda th: np.concatenate([[lw], th])                      # noqa: E731
        r = _fit(lambda th, w: spec(full(th), w), ws, Is, [g[1:] for g in guesses])
        r.x = full(r.x)
        return r
    return _fit(spec, ws, Is, guesses)


def fit_position_sensing(logs: list[FlightLog], h: float, max_components: int = 2) -> dict:
    """Per pose axis: white position noise std and the drift rate's components (sigma_r, T_r)
    of eq. S2. The white noise is what the whole band says (it alone is flat in db up to the
    Nyquist frequency); the drift rate is fitted below ``F_MAX_HZ`` with the white noise fixed,
    its number of components (1 or 2) chosen by BIC."""
    res, lags = position_residuals(logs, h)
    length = max(log.t[-1] - log.t[0] for log in logs)
    T_max = T_MAX_FACTOR * length
    axes = {}
    for j, a in enumerate(POSE):
        pg = [periodogram(np.diff(r[:, j])) for r in res]
        inc = np.concatenate([np.diff(r[:, j]) for r in res])
        slow = float(np.sqrt(np.mean([(r[-1, j] - r[0, j]) ** 2 for r in res])) / length + 1e-6)
        fast = float(np.std(inc) / h + 1e-9)

        def starts(K, fast=fast, slow=slow, inc=inc):
            guesses = ([(fast, 0.3)], [(slow, 20.0)], [(fast, 1.0)]) if K == 1 else \
                ([(fast, 0.2), (slow, 30.0)], [(fast, 0.5), (slow, 100.0)])
            return [np.array([np.log(np.std(inc) / 2 + 1e-9),
                              *[v for sg, T in g for v in (np.log(sg), _untau(T, T_max))]])
                    for g in guesses]
        ws, Is = [p[0] for p in pg], [p[1] for p in pg]
        white = float(np.exp(_s2_fit(ws, Is, h, T_max, 2, starts(2)).x[0]))
        keep = [w <= 2 * np.pi * F_MAX_HZ * h for w in ws]       # below the sensors' timing
        ws, Is = [w[k] for w, k in zip(ws, keep)], [i[k] for i, k in zip(Is, keep)]
        n = sum(w.shape[0] for w in ws)
        fits = []
        for K in range(1, max_components + 1):
            r = _s2_fit(ws, Is, h, T_max, K, starts(K), white)
            fits.append((2 * r.fun + (len(r.x) - 1) * np.log(n), K, r.x))
        _, K, th = min(fits, key=lambda f: f[0])
        comps = sorted(({"sigma": float(np.exp(th[1 + 2 * i])),
                         "tau_c_s": float(_tau(th[2 + 2 * i], T_max))} for i in range(K)),
                       key=lambda d: d["tau_c_s"])
        spec = _s2(h, T_max, K)
        spread = flight_scale_log_std([i / spec(th, w) for w, i in zip(ws, Is)])
        axes[a] = {"white_std": white, "drift_rate": comps, "flight_log_std": spread,
                   "velocity_lag_s": [float(v) for v in lags[:, j]],
                   "bic": {str(f[1]): float(f[0]) for f in fits}}
    return axes


def spectral_blocks(model: VelocityModel, logs: list[FlightLog]) -> tuple[dict, dict]:
    """The model.yaml ``disturbance:`` (eq. S1 per body axis) and ``sensing:`` (eq. S2 per pose
    axis, plus the white velocity noise of eq. S1) blocks, from the training logs."""
    h = float(np.median(np.concatenate([np.diff(log.t) for log in logs])))
    vel = fit_input_disturbance(model, logs, h)
    pos = fit_position_sensing(logs, h)
    disturbance = {
        "method": "input disturbance with the one-sided density (per log-spaced band) that "
                  "the free-run velocity residual's periodogram gives through the axis' lag "
                  "(eq. S1 of quadsyn.identify.spectral), intensity varying between flights "
                  "(log-power spread flight_log_std over the training flights; a draw is a new "
                  "flight: predictive Student t)",
        "sample_step_s": h,
        "flights": len(logs),
        "axes": {a: {"frequency_hz": v["frequency_hz"], "density": v["density"],
                     "flight_log_std": v["flight_log_std"]} for a, v in vel.items()}}
    sensing = {
        "method": "position: white noise plus a drift whose rate is a sum of first-order "
                  "Gauss-Markov processes (eq. S2), fitted to the position against the "
                  "integrated velocity; velocity: white noise (eq. S1)",
        "sample_step_s": h,
        "flights": len(logs),
        "position": pos,
        "velocity_std": {a: v["velocity_noise_std"] for a, v in vel.items()}}
    return disturbance, sensing


def residual_density(log_residuals: list[np.ndarray], h: float, edges: np.ndarray):
    """(band centres, pooled one-sided density 2 h mean(I)) of residual series at step h."""
    pg = [periodogram(r) for r in log_residuals]
    return band_means(np.concatenate([w for w, _ in pg]) / (2 * np.pi * h),
                      2 * h * np.concatenate([i for _, i in pg]), edges)


def flight_z(flights: int, rng: np.random.Generator) -> float:
    """A new flight's standardized log-intensity: the predictive Student t of a sample of
    ``flights`` flights, t_{n-1} sqrt(1 + 1/n) (the spread itself is estimated from n), cut
    at +-Z_CUT; 0 from a single flight (no spread known)."""
    n = int(flights)
    if n < 2:
        return 0.0
    return float(np.clip(rng.standard_t(n - 1) * np.sqrt(1 + 1 / n), -Z_CUT, Z_CUT))


def flight_factor(log_std: float, z: float) -> float:
    """A draw's power factor: exp(s z - s^2 / 2), s the flights' log-std, z from
    :func:`flight_z` (for z normal, mean 1: the pooled density is the flights' mean)."""
    return float(np.exp(log_std * z - 0.5 * log_std ** 2))
