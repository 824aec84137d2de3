"""``type: offset_free_mpc``: the linear MPC with a constant input-disturbance observer on z.

The z subsystem is augmented with a constant disturbance d on its input (the total thrust)::

    [x; d]+ = [[A, B], [0, 1]] [x; d] + [B; 0] u,     y = (v_z, z) = [I, 0] [x; d]

and a Luenberger observer  z_hat+ = A_bar z_hat + B_bar u + L (C_bar z_hat - y)  estimates d,
with L by pole placement (scipy.signal.place_poles on the dual) or as the steady-state gain of a
Kalman filter (its a-priori covariance from the DARE, scipy.linalg.solve_discrete_are). The
steady-state target and the prediction use d_hat: [[I - A, -B], [C, 0]] [x_s; u_s] =
[B d_hat; r], so a constant thrust bias leaves no offset in z once d_hat has converged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_are

from ..certificates import check
from ..checks import check_vector
from ..errors import RecipeError, SynthesisError
from ..spec import Spec, block, choice, described, flag, number, option, required, vector
from .base import Family, SynthesisContext, register
from .linear_mpc import LinearMPC
from .motor_design import (
    LinearMotorArtifact,
    LinearMotorSpec,
    finish_certificate,
    motor_constraints,
    motor_figures,
    period,
    plain,
    synthesize_linear,
)


def augmented(A, B):
    """(A_bar, B_bar, C_bar) of the z subsystem with a constant input disturbance."""
    n = A.shape[0]
    Ab = np.block([[A, B], [np.zeros((1, n)), np.ones((1, 1))]])
    Bb = np.vstack([B, [[0.0]]])
    Cb = np.hstack([np.eye(n), np.zeros((n, 1))])
    return Ab, Bb, Cb


def observer_pole_placement(Ab, Cb, poles) -> np.ndarray:
    """L with eig(A_bar + L C_bar) = poles (placed on the dual pair (A_bar', C_bar'))."""
    from scipy.signal import place_poles  # here: scipy.signal costs ~1 s to import
    res = place_poles(Ab.T, Cb.T, poles)
    return -res.gain_matrix.T


def observer_kalman(Ab, Bb, Cb, q_x, q_d, r_y) -> np.ndarray:
    """Steady-state Kalman gain in the observer convention L (z_hat+ = A z_hat + B u
    + L (C z_hat - y)).

    The a-priori covariance P solves the filter's DARE, P = A P A' - A P C' (C P C' + R)^-1
    C P A' + Q (scipy's control DARE on the dual pair (A', C')); K = P C' (C P C' + R)^-1 is
    the gain a predict/update Kalman filter settles to, and the one-step predictor
    z+ = A z + B u + A K (y - C z) gives L = -A K.

    Parameters
    ----------
    Ab, Bb, Cb : ndarray
        The augmented z subsystem (:func:`augmented`); ``Bb`` is not needed by the gain and is
        taken for the symmetry with the filter's model.
    q_x : array_like, shape (2,)
        Process-noise variances on (v_z, z).
    q_d : float
        Random-walk variance of the disturbance.
    r_y : array_like, shape (2,)
        Measurement-noise variances on (v_z, z).
    """
    del Bb                                   # the gain does not depend on the input
    Q = np.diag(np.concatenate([np.asarray(q_x, float), [float(q_d)]]))
    R = np.diag(np.asarray(r_y, float))
    try:
        P = solve_discrete_are(Ab.T, Cb.T, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise SynthesisError(f"observer: no steady-state Kalman gain (the Riccati equation has "
                             f"no stabilizing solution: {exc})") from None
    K = np.linalg.solve(Cb @ P @ Cb.T + R, Cb @ P).T      # P C' (C P C' + R)^-1, S symmetric
    L = -Ab @ K
    if not np.all(np.isfinite(L)):
        raise SynthesisError("observer: the steady-state Kalman gain is not finite")
    return L


@described('vector of 3', 'distinct, each in (-1, 1)')
def _poles(value, key):
    poles = check_vector(value, key, 3)
    if np.any(np.abs(poles) >= 1):
        raise RecipeError(f"{key} should lie inside the unit circle but are {poles.tolist()}")
    if len(set(np.round(poles, 12))) < 3:
        raise RecipeError(f"{key} should be distinct (two outputs, three states) but are "
                          f"{poles.tolist()}")
    return poles


OBSERVER_DEFAULTS = {"pole_placement": {"poles": np.array([0.5, 0.6, 0.7])},
                     "kalman": {"process_noise": np.array([1e-4, 1e-4]),
                                "disturbance_noise": 1e-1,
                                "measurement_noise": np.array([1e-4, 1e-4])}}


@dataclass(frozen=True)
class ObserverSpec(Spec):
    """``observer:``: pole placement (``poles``) or a steady-state Kalman gain (noise levels)."""

    type: str = option(choice(*OBSERVER_DEFAULTS), "pole_placement",
                       doc="the z disturbance observer: pole placement or a steady-state Kalman "
                           "gain")
    enabled: bool = option(flag(), True,
                           doc="estimate the disturbance (false: the plain linear MPC)")
    poles: np.ndarray | None = option(_poles, None,
                                      doc="pole_placement: the observer's discrete-time poles")
    process_noise: np.ndarray | None = option(vector(2, positive=True), None,
                                              doc="kalman: process noise on z and its rate "
                                                  "(standard deviations)")
    disturbance_noise: float | None = option(number(positive=True), None,
                                             doc="kalman: random-walk noise of the disturbance")
    measurement_noise: np.ndarray | None = option(vector(2, positive=True), None,
                                                  doc="kalman: noise on the measured z and its "
                                                      "rate")

    def check(self, key, ctx):
        own = OBSERVER_DEFAULTS[self.type]
        for other, keys in OBSERVER_DEFAULTS.items():
            for k in keys:
                if other != self.type and getattr(self, k) is not None:
                    raise RecipeError(f"{key}.{k} is a key of observer type {other}, "
                                      f"not of {self.type}")
        return self.replace(**{k: v if getattr(self, k) is None else getattr(self, k)
                               for k, v in own.items()})

    def artifact(self) -> dict:
        """The keys of this observer type, as the artifact records them."""
        return {"type": self.type, "enabled": self.enabled,
                **{k: getattr(self, k) for k in OBSERVER_DEFAULTS[self.type]}}


@described('mapping or null', '', spec=ObserverSpec)
def _observer(value, key):
    return ObserverSpec.parse({} if value is None else value, key)


@dataclass(frozen=True, kw_only=True)
class OffsetFreeSpec(LinearMotorSpec):
    """``type: offset_free_mpc``: the linear MPC's keys plus the z disturbance observer."""

    observer: ObserverSpec = option(_observer, ObserverSpec.parse({}, "observer"),
                                    doc="the disturbance observer")


def synthesize(spec: OffsetFreeSpec, ctx: SynthesisContext) -> dict:
    """Linear-MPC synthesis plus the z observer gain and its eigenvalues."""
    key = ctx.key
    art = synthesize_linear(spec, key, "offset_free_mpc")
    obs = spec.observer
    z = art["subsystems"]["z"]
    Ab, Bb, Cb = augmented(np.asarray(z["A"]), np.asarray(z["B"]))
    if obs.type == "pole_placement":
        L = observer_pole_placement(Ab, Cb, obs.poles)
    else:
        L = observer_kalman(Ab, Bb, Cb, obs.process_noise, obs.disturbance_noise,
                            obs.measurement_noise)
    eig = np.linalg.eigvals(Ab + L @ Cb)
    if np.max(np.abs(eig)) >= 1:
        raise SynthesisError(f"{key}.observer: the error dynamics are unstable "
                             f"(spectral radius {np.max(np.abs(eig)):.4g})")
    art["observer"] = plain({**obs.artifact(), "subsystem": "z",
                             "measured": ["v_z", "z"], "A_bar": Ab, "B_bar": Bb, "C_bar": Cb,
                             "L": L, "error_eigenvalues_abs": np.sort(np.abs(eig)),
                             "disturbance_units": "F (total thrust), as the z input"})
    rho = float(np.max(np.abs(eig)))
    art["certificate"]["observer"] = check(1 - rho, spectral_radius=rho)
    finish_certificate(art["certificate"])
    return art


class OffsetFreeMPC(LinearMPC):
    """LinearMPC whose z subsystem uses the observer's (v_z, z, d) estimate."""

    def __init__(self, artifact: dict):
        super().__init__(artifact)
        obs = artifact["observer"]
        self.enabled = bool(obs.get("enabled", True))
        self.Ab, self.Bb, self.Cb, self.L = (np.asarray(obs[k], float)
                                             for k in ("A_bar", "B_bar", "C_bar", "L"))
        self.reset()

    def reset(self):
        super().reset()
        self.z_hat = None
        self.d_hat = 0.0

    def __call__(self, t, x, ref) -> np.ndarray:
        x = np.asarray(x, float)
        y = x[[8, 11]]                                     # measured (v_z, z)
        if self.z_hat is None:
            self.z_hat = np.append(y, 0.0)
        self.d_hat = float(self.z_hat[2]) if self.enabled else 0.0
        u = self._compute(t, x, ref, {"z": self.d_hat},
                          {"z": self.z_hat[:2]} if self.enabled else None)
        Fz = float(self.last_dv[0])                      # the thrust deviation applied
        # z_hat+ = A_bar z_hat + B_bar u + L (C_bar z_hat - y)
        self.z_hat = self.Ab @ self.z_hat + self.Bb.ravel() * Fz + self.L @ (self.Cb @ self.z_hat
                                                                              - y)
        self.diagnostics["d_hat"] = self.d_hat
        return u


def build(artifact: dict) -> OffsetFreeMPC:
    return OffsetFreeMPC(artifact)


@dataclass(frozen=True, kw_only=True)
class OffsetFreeArtifact(LinearMotorArtifact):
    """``offset_free_mpc``'s YAML: the linear MPC's and the disturbance observer's."""

    observer: dict = required(block(), doc="the augmented model, gain and noise figures")


OFFSET_FREE_MPC = register(Family("offset_free_mpc", "motor", OffsetFreeSpec, synthesize, build,
                                  artifact=OffsetFreeArtifact, period=period,
                                  constraints=motor_constraints, figures=motor_figures))
