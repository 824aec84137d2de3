"""Certificates: named numerical checks with margins, and the block an artifact carries.

A check's ``margin`` is signed so that the check passes exactly when ``margin >= 0``; ``passed``
is derived from it here and never typed in by a family. Where floating point cannot decide a
condition that holds with equality in exact arithmetic, the check states its numerical
``tolerance`` and the margin includes it (the requirement is ``value >= -tolerance``, so
``margin = value + tolerance``; ``value`` is kept beside it). A check that informs but does not
gate the guarantee is marked ``gating: False``: it is shown, and its failure does not fail the
certificate.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def check(value: float, *, tolerance: float = 0.0, gating: bool = True, **info) -> dict:
    """One named check: ``value >= -tolerance`` is the requirement."""
    value = float(value)
    margin = value + float(tolerance)
    out = {"passed": bool(np.isfinite(margin) and margin >= 0.0), "margin": margin}
    if tolerance:
        out.update(value=value, tolerance=float(tolerance))
    if not gating:
        out["gating"] = False
    out.update(info)
    return out


def certificate(checks: Mapping[str, dict], guarantee: str) -> dict:
    """The artifact's ``certificate`` block: every check, the guarantee, and ``passed``.

    ``passed`` is true when every gating check passed; each check's own ``passed`` must agree
    with its margin (a check built by hand that claims to pass with a negative margin is an
    internal error, not a certificate).
    """
    for name, c in checks.items():
        if "margin" in c and c["margin"] is not None and bool(c["passed"]) != (c["margin"] >= 0):
            raise ValueError(f"certificate check {name!r}: passed={c['passed']} disagrees with "
                             f"margin {c['margin']!r}")
    passed = all(bool(c["passed"]) for c in checks.values() if c.get("gating", True))
    return {"passed": passed, "checks": dict(checks), "guarantee": guarantee}


def failed(cert: Mapping) -> list[str]:
    """Names of the gating checks that failed."""
    return [n for n, c in cert.get("checks", {}).items()
            if c.get("gating", True) and not c["passed"]]


def check_passed(c: Mapping) -> bool:
    """Whether a recorded check passed, derived from its ``margin`` (finite and >= 0) as
    :func:`check` does; only a check that records no margin is taken at its stated ``passed``."""
    margin = c.get("margin")
    if margin is None:
        return bool(c.get("passed"))
    try:
        margin = float(margin)
    except (TypeError, ValueError):
        return False
    return bool(np.isfinite(margin) and margin >= 0.0)


def is_gating(c: Mapping) -> bool:
    """Whether a check gates the guarantee (every check does unless marked ``gating: False``)."""
    return c.get("gating", True) is not False
