"""The rigid body behind its velocity loop, vectorized over draws: one call, every draw's
right-hand side.

:class:`BatchVelocityLoop` is :meth:`quadsyn.models.velocity_loop.VelocityLoopPlant.f` with the
state as an (nx, n) array (column b: one draw), the same operations in the same order on whole
rows, so column b equals the one-draw right-hand side to rounding (the 4 x 4 mixing products
and the norm of the thrust vector are summed by other kernels: differences of an ulp). Draws
may differ in the mismatch factors (mass, inertia, drag, delays); every other parameter must be
shared (:func:`batchable_plants` says which plants qualify).
"""

from __future__ import annotations

import numpy as np

from ..models.velocity_loop import VelocityLoopPlant, observe_state

_SHARED = ("k_v", "k_i", "xi_max", "att_wn", "att_zeta", "k_r", "tilt_max", "motor_tau")


def batchable_plants(plants) -> bool:
    """Whether :class:`BatchVelocityLoop` flies these plants exactly: velocity-loop rigid
    bodies without motor lag that differ at most in mass, inertia, drag and delays."""
    p0 = plants[0]
    if any(type(p) is not VelocityLoopPlant for p in plants) or p0.loop.motor_tau > 0:
        return False
    af0 = p0.airframe
    for p in plants:
        af = p.airframe
        if any(getattr(p.loop, k) != getattr(p0.loop, k) for k in _SHARED):
            return False
        if (af.g, af.u_min, af.u_max) != (af0.g, af0.u_min, af0.u_max) or \
                not np.array_equal(p.T, p0.T) or not np.array_equal(p.T_inv, p0.T_inv):
            return False
    return True


class BatchVelocityLoop:
    """:class:`VelocityLoopPlant` for ``plants`` (one per draw), vectorized over draws.

    Parameters
    ----------
    plants : sequence of VelocityLoopPlant
        One plant per draw (see :func:`batchable_plants`).
    native : bool
        Step with the compiled RK4 piece where it can be built (else numpy).
    """

    def __init__(self, plants, native: bool = True):
        if not batchable_plants(plants):
            raise ValueError("these plants cannot be flown as one batch")
        p0 = plants[0]
        self.plants = list(plants)
        self.nx, self.nu = len(p0.state_names), len(p0.input_names)
        lp, af = p0.loop, p0.airframe
        self.kv, self.ki = p0._kv, p0._ki
        self.xi_max, self.tilt_max, self.k_r = lp.xi_max, lp.tilt_max, lp.k_r
        self.c_att = lp.att_wn * lp.att_wn            # wn * wn, as attitude_motors groups it
        self.c_rate = 2 * lp.att_zeta * lp.att_wn      # 2 * z * wn
        self.g, self.u_min, self.u_max = af.g, af.u_min, af.u_max
        self.T, self.T_inv = p0.T, p0.T_inv
        self.delay = np.array([p.delay_s for p in plants], float)           # (B, nu)
        mass = np.array([p.airframe.mass for p in plants], float)
        inertia = np.array([p.airframe.inertia for p in plants], float)     # (B, 3)
        drag = np.array([p._drag for p in plants], float)                   # (B, 3)
        self._uniform = bool(np.all(mass == mass[0]) and np.all(inertia == inertia[0])
                             and np.all(drag == drag[0]))
        self._mass, self._inertia, self._drag = mass, inertia.T.copy(), drag.T.copy()
        from .batch_native import constants, native_rk4
        self.native = native_rk4() if native else None
        self._k = constants(self) if self.native is not None else None

    def rk4(self, x: np.ndarray, u: np.ndarray, w: np.ndarray | None, h: np.ndarray,
            cols: np.ndarray | None = None) -> None:
        """One RK4 piece of length ``h`` (n,) of the draws ``cols`` (None: all), in place in
        ``x`` (nx, B), under ``u`` (4, n) and wind ``w`` (3, n): compiled where
        :func:`quadsyn.sim.batch_native.native_rk4` built it (``native``), else numpy."""
        if self.native is not None:
            n = x.shape[1] if cols is None else cols.shape[0]
            arrs = [np.ascontiguousarray(a, float) for a in (u, h)]
            wc = None if w is None else np.ascontiguousarray(w, float)
            cc = None if cols is None else np.ascontiguousarray(cols, np.int64)
            ptr = (lambda a: None if a is None else a.ctypes.data)
            self.native(n, x.shape[1], x.ctypes.data, ptr(cc), arrs[0].ctypes.data, ptr(wc),
                        arrs[1].ctypes.data, self._mass.ctypes.data, self._inertia.ctypes.data,
                        self._drag.ctypes.data, self._k)
            return
        xs = x if cols is None else x[:, cols]
        k1 = self.f(xs, u, w, cols)
        k2 = self.f(xs + 0.5 * h * k1, u, w, cols)
        k3 = self.f(xs + 0.5 * h * k2, u, w, cols)
        k4 = self.f(xs + h * k3, u, w, cols)
        xs = xs + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if cols is None:
            x[:] = xs
        else:
            x[:, cols] = xs

    def _params(self, cols):
        if self._uniform:
            return (self._mass[0], *self._inertia[:, 0], self._drag[:, :1])
        if cols is None:
            return (self._mass, *self._inertia, self._drag)
        return (self._mass[cols], *self._inertia[:, cols], self._drag[:, cols])

    def f(self, x: np.ndarray, u: np.ndarray, w: np.ndarray | None, cols=None) -> np.ndarray:
        """State derivatives (nx, n) of the draws ``cols`` (None: all) in states ``x`` (nx, n)
        under commands ``u`` (4, n) and world wind ``w`` (3, n) (None: still air)."""
        mass, Jx, Jy, Jz, drag = self._params(cols)
        wa, wb, wg, a, b, g = x[0], x[1], x[2], x[3], x[4], x[5]
        sa, ca_, sb, cb, sg, cg = np.sin(a), np.cos(a), np.sin(b), np.cos(b), np.sin(g), np.cos(g)
        v0, v1, v2 = x[6], x[7], x[8]
        # the inner loops (VelocityLoopPlant.motor_command)
        vh0, vh1 = cg * v0 + sg * v1, -sg * v0 + cg * v1
        e0, e1, e2 = u[0] - vh0, u[1] - vh1, u[2] - v2
        f0 = self.kv[0] * e0 + self.ki[0] * x[12]
        f1 = self.kv[1] * e1 + self.ki[1] * x[13]
        f2 = self.kv[2] * e2 + self.ki[2] * x[14] + self.g
        norm = np.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
        a_d = np.arcsin(np.minimum(np.maximum(-f1 / norm, -1.0), 1.0))   # np.clip's values
        b_d = np.arctan2(f0, f2)
        yaw_acc = self.k_r * (u[3] - (sa * wb + ca_ * wg) / cb)
        tilt = np.hypot(a_d, b_d)
        over = tilt > self.tilt_max
        if over.any():
            a_d = np.where(over, a_d * self.tilt_max / tilt, a_d)
            b_d = np.where(over, b_d * self.tilt_max / tilt, b_d)
        M = np.empty((4, x.shape[1]))
        M[0] = mass * norm
        M[1] = Jx * (self.c_att * _wrap(a_d - a) - self.c_rate * wa)
        M[2] = Jy * (self.c_att * _wrap(b_d - b) - self.c_rate * wb)
        M[3] = Jz * yaw_acc
        motors = np.minimum(np.maximum(self.T_inv @ M, self.u_min), self.u_max)
        F, Ma, Mb, Mg = self.T @ motors
        # the rigid body (rigid_body._dynamics) with drag against the wind
        dx = np.empty_like(x)
        dx[0] = (Ma - (Jz - Jy) * wb * wg) / Jx
        dx[1] = (Mb - (Jx - Jz) * wa * wg) / Jy
        dx[2] = (Mg - (Jy - Jx) * wa * wb) / Jz
        dx[3] = wa + sa * sb / cb * wb + ca_ * sb / cb * wg
        dx[4] = ca_ * wb - sa * wg
        dx[5] = (sa * wb + ca_ * wg) / cb
        acc = F / mass
        r0, r1, r2 = (v0, v1, v2) if w is None else (v0 - w[0], v1 - w[1], v2 - w[2])
        d0 = -drag[0] * (cg * r0 + sg * r1) / mass
        d1 = -drag[1] * (-sg * r0 + cg * r1) / mass
        d2 = -drag[2] * r2 / mass
        dx[6] = acc * (cg * sb * ca_ + sg * sa) + (cg * d0 - sg * d1)
        dx[7] = acc * (sg * sb * ca_ - cg * sa) + (sg * d0 + cg * d1)
        dx[8] = acc * cb * ca_ - self.g + d2
        dx[9:12] = x[6:9]
        lim = self.xi_max                                 # clamped integrator (anti-windup)
        for i, e in enumerate((e0, e1, e2)):
            xi = x[12 + i]
            dx[12 + i] = np.where((np.abs(xi) >= lim) & (np.sign(e) == np.sign(xi)), 0.0, e)
        return dx

    def observe(self, x: np.ndarray) -> np.ndarray:
        """(8, n): :meth:`VelocityLoopPlant.observe` of every column (the same function)."""
        return observe_state(x)


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi
