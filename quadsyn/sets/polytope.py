"""Polytopes in H-representation {x : A x <= b}, with the LP tools the invariant-set code needs.

Linear programs are solved by scipy.optimize.linprog (HiGHS). Rows are kept normalized
(||a_i|| = 1) so that ``b_i`` is the distance of facet i from the origin and tolerances are
absolute distances.
"""

from __future__ import annotations

import numpy as np

TOL = 1e-9
_BIG = 1e9


def _lp(c, A, b, bounds=None):
    """min c'x s.t. A x <= b (free x unless ``bounds``); returns the scipy result."""
    from scipy.optimize import linprog  # here: scipy.optimize costs ~0.5 s to import
    n = len(c)
    return linprog(c, A_ub=A, b_ub=b, bounds=bounds if bounds is not None else [(None, None)] * n,
                   method="highs")


class Polytope:
    """The set {x : A x <= b}; rows are normalized and exact duplicates dropped on creation.

    Parameters
    ----------
    A : array_like (m, n)
    b : array_like (m,)
    """

    def __init__(self, A, b):
        A = np.atleast_2d(np.asarray(A, float))
        b = np.asarray(b, float).reshape(-1)
        if A.shape[0] != b.shape[0]:
            raise ValueError(f"A has {A.shape[0]} rows but b has {b.shape[0]}")
        norm = np.linalg.norm(A, axis=1)
        zero = norm < 1e-14
        self.trivially_empty = bool(np.any(b[zero] < -TOL))
        A, b, norm = A[~zero], b[~zero], norm[~zero]
        A, b = A / norm[:, None], b / norm
        if A.shape[0]:
            key = np.round(np.column_stack([A, b]), 12)
            _, keep = np.unique(key, axis=0, return_index=True)
            keep.sort()
            A, b = A[keep], b[keep]
        self.A, self.b = A, b
        self.dim = A.shape[1] if A.size else np.atleast_2d(np.asarray(A)).shape[1]

    @classmethod
    def box(cls, lower, upper) -> Polytope:
        """The box lower <= x <= upper (infinite entries leave that side open)."""
        lower, upper = np.asarray(lower, float), np.asarray(upper, float)
        n = lower.shape[0]
        rows, rhs = [], []
        for i in range(n):
            if np.isfinite(upper[i]):
                rows.append(np.eye(n)[i]), rhs.append(upper[i])
            if np.isfinite(lower[i]):
                rows.append(-np.eye(n)[i]), rhs.append(-lower[i])
        return cls(np.array(rows).reshape(-1, n), rhs)

    @property
    def n_rows(self) -> int:
        return self.A.shape[0]

    def intersect(self, other: Polytope) -> Polytope:
        return Polytope(np.vstack([self.A, other.A]), np.concatenate([self.b, other.b]))

    def contains(self, x, tol: float = 1e-9) -> np.ndarray | bool:
        """Whether x (n,) or each row of x (k, n) satisfies A x <= b + tol."""
        x = np.asarray(x, float)
        ok = np.all(x @ self.A.T <= self.b + tol, axis=-1)
        return bool(ok) if x.ndim == 1 else ok

    def support(self, d) -> float:
        """h(d) = max d'x over the polytope (inf if unbounded, -inf if empty).

        HiGHS's presolve can report a feasible but unbounded LP as infeasible, so an
        "infeasible" answer is confirmed by a feasibility LP (zero objective) before -inf is
        returned; a feasible set then means the direction is unbounded.
        """
        res = _lp(-np.asarray(d, float), self.A, self.b)
        if res.status == 2:
            feas = _lp(np.zeros(self.dim), self.A, self.b)
            return np.inf if feas.status == 0 else -np.inf
        if res.status == 3:
            return np.inf
        if res.status != 0:
            raise RuntimeError(f"support LP failed: {res.message}")
        return float(-res.fun)

    def chebyshev(self) -> tuple[np.ndarray | None, float]:
        """Centre and radius of the largest inscribed ball (max r: a_i'x + r <= b_i).

        Returns (None, -inf) if the polytope is empty; the radius is capped at 1e9 for
        unbounded sets.
        """
        if self.trivially_empty:
            return None, -np.inf
        n = self.dim
        if self.n_rows == 0:
            return np.zeros(n), np.inf
        A = np.column_stack([self.A, np.ones(self.n_rows)])   # a_i'x + r ||a_i|| <= b_i
        c = np.zeros(n + 1)
        c[-1] = -1.0
        res = _lp(c, A, self.b, bounds=[(None, None)] * n + [(None, _BIG)])
        if res.status != 0:
            return None, -np.inf
        return res.x[:n], float(res.x[-1])

    def is_empty(self, tol: float = 1e-9) -> bool:
        """True when the polytope has no interior (an inscribed ball of radius <= tol)."""
        return self.chebyshev()[1] <= tol

    def is_bounded(self) -> bool:
        return all(np.isfinite(self.support(d)) for d in np.vstack([np.eye(self.dim),
                                                                    -np.eye(self.dim)]))

    def minimal(self, tol: float = 1e-9) -> Polytope:
        """The same set without redundant rows (row i is redundant when max a_i'x over the other
        rows, with row i relaxed by 1, stays <= b_i + tol)."""
        A, b = self.A.copy(), self.b.copy()
        keep = np.ones(A.shape[0], bool)
        for i in range(A.shape[0]):
            keep[i] = False
            bi = np.concatenate([b[keep], [b[i] + 1.0]])
            res = _lp(-A[i], np.vstack([A[keep], A[i]]), bi)
            if res.status == 2:          # infeasible: the set is empty; keep the row as witness
                keep[i] = True
                continue
            keep[i] = not (res.status == 0 and -res.fun <= b[i] + tol)
        return Polytope(A[keep], b[keep])

    def subset_of(self, other: Polytope, tol: float = 1e-9) -> tuple[bool, float]:
        """Whether self is inside other: max over self of a_j'x - b_j <= tol for every row j.

        Returns (inside, margin) with margin = min_j (b_j - max a_j'x) (>= 0 when inside).
        """
        margin = np.inf
        for a, bj in zip(other.A, other.b):
            margin = min(margin, bj - self.support(a))
        return bool(margin >= -tol), float(margin)

    def vertices(self) -> np.ndarray:
        """Vertices of a bounded, full-dimensional polytope (HalfspaceIntersection)."""
        center, r = self.chebyshev()
        if center is None or r <= 1e-12:
            return np.zeros((0, self.dim))
        if self.dim == 1:
            lo, hi = -self.support([-1.0]), self.support([1.0])
            return np.array([[lo], [hi]])
        from scipy.spatial import ConvexHull, HalfspaceIntersection
        hs = HalfspaceIntersection(np.column_stack([self.A, -self.b]), center)
        pts = hs.intersections
        if pts.shape[0] > self.dim:
            pts = pts[ConvexHull(pts).vertices]
        return pts

    def projection(self, dims) -> np.ndarray:
        """Vertices of the projection onto two coordinates, ordered around the polygon."""
        pts = self.vertices()[:, list(dims)]
        if pts.shape[0] < 3:
            return pts
        from scipy.spatial import ConvexHull
        hull = ConvexHull(pts)
        return pts[hull.vertices]

    def volume(self) -> float:
        v = self.vertices()
        if v.shape[0] <= self.dim:
            return 0.0
        if self.dim == 1:
            return float(v.max() - v.min())
        from scipy.spatial import ConvexHull
        return float(ConvexHull(v).volume)

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        eye = np.eye(self.dim)
        return (np.array([-self.support(-e) for e in eye]),
                np.array([self.support(e) for e in eye]))

    def to_dict(self) -> dict:
        """Plain-Python H-representation: {A: rows, b: list}."""
        return {"A": [[float(v) for v in row] for row in self.A],
                "b": [float(v) for v in self.b]}
