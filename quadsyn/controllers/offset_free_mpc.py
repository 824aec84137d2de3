"""``type: offset_free_mpc``: the linear MPC with a constant input-disturbance observer on z.

The z subsystem is augmented with a constant disturbance d on its input (the total thrust)::

    [x; d]+ = [[A, B], [0, 1]] [x; d] + [B; 0] u,     y = (v_z, z) = [I, 0] [x; d]

and a Luenberger observer  z_hat+ = A_bar z_hat + B_bar u + L (C_bar z_hat - y)  estimates d,
with L by pole placement (scipy.signal.place_poles on the dual) or as the steady-state gain of a
Kalman filter (filterpy, iterated to convergence). The steady-state target and the prediction
use d_hat: [[I - A, -B], [C, 0]] [x_s; u_s] = [B d_hat; r], so a constant thrust bias leaves no
offset in z once d_hat has converged.
"""

from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter
from scipy.signal import place_poles

from ..checks import check_choice, check_float, check_keys, check_vector
from ..errors import RecipeError, SynthesisError
from .base import Family, register
from .linear_mpc import LinearMPC
from .motor_design import (
    finish_certificate,
    motor_constraints,
    motor_figures,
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
    res = place_poles(Ab.T, Cb.T, poles)
    return -res.gain_matrix.T


def observer_kalman(Ab, Bb, Cb, q_x, q_d, r_y, iterations=5000, tol=1e-12) -> np.ndarray:
    """Steady-state Kalman gain from filterpy's KalmanFilter iterated until P settles,
    returned in the observer convention L (z_hat+ = A z_hat + B u + L (C z_hat - y))."""
    nz, ny = Ab.shape[0], Cb.shape[0]
    kf = KalmanFilter(dim_x=nz, dim_z=ny, dim_u=1)
    kf.F, kf.B, kf.H = Ab, Bb, Cb
    kf.Q = np.diag(np.concatenate([q_x, [q_d]]))
    kf.R = np.diag(r_y)
    kf.P = np.eye(nz)
    prev = None
    for _ in range(iterations):
        kf.predict(u=np.zeros(1))
        kf.update(np.zeros(ny))
        if prev is not None and np.max(np.abs(kf.K - prev)) < tol:
            break
        prev = kf.K.copy()
    else:
        raise SynthesisError("observer: the Kalman gain did not converge")
    # the filter's one-step predictor: z+ = A z + B u + A K (y - C z)
    return -Ab @ kf.K


def _observer_spec(spec, key):
    spec = check_keys(spec if spec is not None else {}, key,
                      ("type", "poles", "process_noise", "disturbance_noise",
                       "measurement_noise", "enabled"))
    kind = check_choice(spec.get("type", "pole_placement"), f"{key}.type",
                        ("pole_placement", "kalman"))
    out = {"type": kind, "enabled": spec.get("enabled", True)}
    if not isinstance(out["enabled"], bool):
        raise RecipeError(f"{key}.enabled should be true or false but is {out['enabled']!r}")
    if kind == "pole_placement":
        poles = check_vector(spec.get("poles", [0.5, 0.6, 0.7]), f"{key}.poles", 3)
        if np.any(np.abs(poles) >= 1):
            raise RecipeError(f"{key}.poles should lie inside the unit circle but are "
                                 f"{poles.tolist()}")
        if len(set(np.round(poles, 12))) < 3:
            raise RecipeError(f"{key}.poles should be distinct (two outputs, three states) but "
                              f"are {poles.tolist()}")
        out["poles"] = poles
    else:
        out["process_noise"] = check_vector(spec.get("process_noise", [1e-4, 1e-4]),
                                            f"{key}.process_noise", 2, positive=True)
        out["disturbance_noise"] = check_float(spec.get("disturbance_noise", 1e-1),
                                               f"{key}.disturbance_noise", positive=True)
        out["measurement_noise"] = check_vector(spec.get("measurement_noise", [1e-4, 1e-4]),
                                                f"{key}.measurement_noise", 2, positive=True)
    return out


def synthesize(spec: dict, key: str, context=None) -> dict:
    """Linear-MPC synthesis plus the z observer gain and its eigenvalues."""
    art, _ = synthesize_linear({k: v for k, v in spec.items() if k != "observer"}, key)
    obs = _observer_spec(spec.get("observer"), f"{key}.observer")
    z = art["subsystems"]["z"]
    Ab, Bb, Cb = augmented(np.asarray(z["A"]), np.asarray(z["B"]))
    if obs["type"] == "pole_placement":
        L = observer_pole_placement(Ab, Cb, obs["poles"])
    else:
        L = observer_kalman(Ab, Bb, Cb, obs["process_noise"], obs["disturbance_noise"],
                            obs["measurement_noise"])
    eig = np.linalg.eigvals(Ab + L @ Cb)
    if np.max(np.abs(eig)) >= 1:
        raise SynthesisError(f"{key}.observer: the error dynamics are unstable "
                             f"(spectral radius {np.max(np.abs(eig)):.4g})")
    art["observer"] = plain({**{k: v for k, v in obs.items()}, "subsystem": "z",
                             "measured": ["v_z", "z"], "A_bar": Ab, "B_bar": Bb, "C_bar": Cb,
                             "L": L, "error_eigenvalues_abs": np.sort(np.abs(eig)),
                             "disturbance_units": "F (total thrust), as the z input"})
    rho = float(np.max(np.abs(eig)))
    art["certificate"]["observer"] = {"passed": True, "spectral_radius": rho, "margin": 1 - rho}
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
        Fz = float(self._last_dv[0])                      # the thrust deviation applied
        # z_hat+ = A_bar z_hat + B_bar u + L (C_bar z_hat - y)
        self.z_hat = self.Ab @ self.z_hat + self.Bb.ravel() * Fz + self.L @ (self.Cb @ self.z_hat
                                                                              - y)
        self.diagnostics["d_hat"] = self.d_hat
        return u


def build(artifact: dict, context=None) -> OffsetFreeMPC:
    return OffsetFreeMPC(artifact)


OFFSET_FREE_MPC = register(Family(spec=None, type="offset_free_mpc", level="motor",
                                          synthesize=synthesize, build=build,
                                          constraints=motor_constraints, figures=motor_figures))
