"""Dense QPs with constant matrices, solved step after step with new vectors.

Both classes solve::

    min  1/2 z' H z + g' z
    s.t. lbx <= z <= ubx,   lba <= A z <= uba

for fixed H and A, built once; ``solve`` takes only the vectors. :class:`DaqpQP` calls DAQP
through its own Python API (``daqp.Model``: the workspace and the factorization of H are set up
once, each step updates the vectors and DAQP starts from its previous working set);
:class:`ConicQP` goes through CasADi's ``conic`` interface for every other plugin.
"""

from __future__ import annotations

import casadi as ca
import daqp
import numpy as np

INF = 1e20              # the "no bound" of the callers; DAQP's own infinity is 1e30
_DAQP_INF = 1e30


def _daqp_bound(v: np.ndarray) -> np.ndarray:
    return np.where(np.abs(v) >= INF, np.sign(v) * _DAQP_INF, v)


class DaqpQP:
    """The QP through ``daqp.Model``: no CasADi call, no allocation beyond DAQP's own.

    Parameters
    ----------
    H : (n, n) array, positive definite
    A : (m, n) array
    """

    plugin = "daqp"

    def __init__(self, H: np.ndarray, A: np.ndarray):
        self.n, self.m = H.shape[0], A.shape[0]
        self._H = np.ascontiguousarray(H, float)
        self._A = np.ascontiguousarray(A, float).reshape(self.m, self.n)
        self._bu = np.zeros(self.n + self.m)        # simple bounds first, then the rows of A
        self._bl = np.zeros(self.n + self.m)
        self._sense = np.zeros(self.n + self.m, dtype=np.intc)
        self.model = daqp.Model()
        self._setup(np.zeros(self.n))
        self._cold = False

    def _setup(self, g):
        self._bu[:] = _DAQP_INF
        self._bl[:] = -_DAQP_INF
        flag, _ = self.model.setup(self._H, g, self._A, self._bu, self._bl, self._sense)
        if flag < 0:
            raise ValueError(f"DAQP refused the QP matrices (setup exit flag {flag})")

    def reset(self):
        """Forget the working set: the next solve starts with no active constraint."""
        self._cold = True

    def solve(self, g, lbx, ubx, lba, uba, warm: bool = True):
        """Return (z, lam, ok, status, iterations); lam holds bounds first, then rows."""
        self._bl[:self.n], self._bu[:self.n] = lbx, ubx
        self._bl[self.n:], self._bu[self.n:] = lba, uba
        self._bl[:] = _daqp_bound(self._bl)
        self._bu[:] = _daqp_bound(self._bu)
        if not warm or self._cold:
            self._cold = False
            self._sense[:] = 0
            self.model.update(f=g, bupper=self._bu, blower=self._bl, sense=self._sense)
        else:
            self.model.update(f=g, bupper=self._bu, blower=self._bl)
        z, _, flag, info = self.model.solve()
        ok = flag > 0
        if not ok:                               # the working set of a failed solve is no start
            self._setup(g)
        return z, info["lam"], ok, f"daqp exit flag {flag}", int(info["iterations"])


class ConicQP:
    """The QP through CasADi's ``conic`` interface with the named plugin.

    Parameters
    ----------
    H, A : arrays
    plugin : str
        A CasADi conic plugin (``daqp``, ``qrqp``, ``osqp``, ``hpipm``, ``proxqp``, ``qpoases``).
    """

    def __init__(self, H: np.ndarray, A: np.ndarray, plugin: str):
        self.plugin = plugin
        self._H, self._A = ca.DM(H), ca.DM(A)
        opts = {"print_time": False, "error_on_fail": False}
        if plugin == "osqp":
            opts["osqp"] = {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7}
        elif plugin == "qrqp":
            opts["print_iter"] = False
            opts["print_header"] = False
        elif plugin == "qpoases":
            opts["printLevel"] = "none"
        elif plugin == "hpipm":
            opts["hpipm"] = {"iter_max": 100}
        self.qp = ca.conic("qp_" + plugin, plugin, {"h": self._H.sparsity(),
                                                    "a": self._A.sparsity()}, opts)
        self.reset()

    def reset(self):
        self._lam_x = self._lam_a = None

    def solve(self, g, lbx, ubx, lba, uba, warm: bool = True, x0=None):
        """Return (z, lam, ok, status, iterations), lam = [lam_x; lam_a]."""
        args = dict(h=self._H, a=self._A, g=g, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        if x0 is not None:
            args["x0"] = x0
        if warm and self._lam_x is not None:
            args["lam_x0"], args["lam_a0"] = self._lam_x, self._lam_a
        sol = self.qp(**args)
        stats = self.qp.stats()
        ok = bool(stats.get("success", False))
        if ok and warm:
            self._lam_x, self._lam_a = sol["lam_x"], sol["lam_a"]
        else:
            self.reset()
        lam = np.concatenate([np.array(sol["lam_x"]).ravel(), np.array(sol["lam_a"]).ravel()])
        return (np.array(sol["x"]).ravel(), lam, ok, str(stats.get("return_status", "")),
                int(stats.get("iter_count", -1)))


def dense_qp(H: np.ndarray, A: np.ndarray, plugin: str, via_casadi: bool = False):
    """The QP object for the recipe's ``solver``: DAQP's own API for ``daqp`` (unless
    ``via_casadi``, kept to measure against), CasADi's conic interface for the others."""
    return DaqpQP(H, A) if plugin == "daqp" and not via_casadi else ConicQP(H, A, plugin)
