"""Maximal positively invariant sets of x+ = A_K x inside a polytope, and their checks.

The set is the fixed point of X_0 = X, X_{k+1} = X_k ∩ pre(X_k) with pre(X) = {x : A_K x in X};
the iteration stops when X_k ⊆ pre(X_k) (checked by one LP per row), which makes X_k invariant
and, being contained in every X_j, maximal.
"""

from __future__ import annotations

import numpy as np

from ..errors import SynthesisError
from .polytope import Polytope


class NotConvergedError(SynthesisError):
    """The iteration X <- X ∩ pre(X) hit its cap before reaching a fixed point."""


def pre(X: Polytope, A: np.ndarray) -> Polytope:
    """pre(X) = {x : A x in X} = {x : H A x <= h}."""
    return Polytope(X.A @ A, X.b)


def max_invariant_set(A: np.ndarray, X: Polytope, *, max_iter: int = 100, tol: float = 1e-9,
                      key: str = "terminal_set") -> tuple[Polytope, int]:
    """The maximal positively invariant set of x+ = A x inside X.

    Parameters
    ----------
    A : (n, n) closed-loop matrix.
    X : the constraint polytope (must hold the origin in its interior).
    max_iter : iteration cap.
    key : the recipe key named in error messages.

    Returns
    -------
    (Omega, iterations)

    Raises
    ------
    SynthesisError
        When X (or an iterate) is empty, or (:class:`NotConvergedError`) the iteration does not
        reach a fixed point in ``max_iter`` steps.
    """
    A = np.asarray(A, float)
    center, r = X.chebyshev()
    if center is None or r <= tol:
        raise SynthesisError(f"{key}: the constraint set is empty, so there is no invariant set")
    if np.any(X.b < -tol):
        worst = float(X.b.min())
        raise SynthesisError(f"{key}: the constraints exclude the equilibrium x = 0 (a row is "
                             f"violated by {-worst:g}), so no invariant set contains it")
    omega = X.minimal(tol)
    for k in range(1, max_iter + 1):
        p = pre(omega, A)
        # fixed point: omega ⊆ pre(omega), i.e. max over omega of (H A) x <= h for every row
        inside, margin = omega.subset_of(p, tol=1e-8)
        if inside:
            if not omega.is_bounded():
                raise SynthesisError(f"{key}: the invariant set is unbounded (the constraints do "
                                     "not see every mode of the closed loop; bound more states)")
            return omega, k - 1
        omega = omega.intersect(p).minimal(tol)
        if omega.is_empty(tol):
            raise SynthesisError(f"{key}: the invariant-set iteration emptied the set at "
                                 f"iteration {k} (constraints leave no invariant set)")
    rho = float(max(abs(np.linalg.eigvals(A))))
    hint = (f"the closed loop is unstable (spectral radius {rho:.4g} >= 1)" if rho >= 1 else
            f"the closed loop is stable (spectral radius {rho:.4g}), so a larger iteration cap "
            "should reach the fixed point")
    raise NotConvergedError(f"{key}: the invariant-set iteration did not converge in {max_iter} "
                            f"iterations ({omega.n_rows} rows, last margin {margin:.3g}); {hint}")


def invariance_margin_lp(A: np.ndarray, P: Polytope) -> float:
    """min_i (b_i - max over P of a_i' A x): >= 0 iff A P ⊆ P (one LP per row)."""
    margin = np.inf
    for a, bi in zip(P.A, P.b):
        margin = min(margin, bi - P.support(A.T @ a))       # b_i - max_{x in P} a_i' A x
    return float(margin)


def sample_polytope(P: Polytope, n: int, seed: int = 0, max_draws: int = 200_000) -> np.ndarray:
    """Up to ``n`` points drawn uniformly from a bounded polytope by rejection from its
    bounding box (seeded), plus its vertices."""
    rng = np.random.default_rng(seed)
    lo, hi = P.bounding_box()
    pts, drawn = [], 0
    while sum(len(p) for p in pts) < n and drawn < max_draws:
        cand = rng.uniform(lo, hi, size=(max(n, 1000), P.dim))
        drawn += cand.shape[0]
        pts.append(cand[P.contains(cand, tol=0.0)])
    samples = np.vstack(pts)[:n] if pts else np.zeros((0, P.dim))
    return np.vstack([samples, P.vertices()])


def invariance_by_sampling(A: np.ndarray, P: Polytope, n: int = 2000, seed: int = 0) -> dict:
    """Seeded Monte-Carlo check of A P ⊆ P on samples and vertices of P.

    Returns {samples, violations, margin} with margin = min over samples of min_i (b_i - a_i'Ax).
    """
    X = sample_polytope(P, n, seed)
    slack = P.b[None, :] - (X @ A.T) @ P.A.T
    return {"samples": int(X.shape[0]), "violations": int(np.sum(slack.min(axis=1) < -1e-9)),
            "margin": float(slack.min()) if X.shape[0] else float("nan")}
